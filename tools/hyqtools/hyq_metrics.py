#!/usr/bin/env python3
"""Metrics of a HyQ trial: NRMSE per phase, gait frequency, phase drift, falls.

NRMSE (used in every plot and table): r_k = sqrt(mean over the 16 network outputs
of (y_target - y_pred)^2) at tick k, divided by R = max - min over all 16 target
channels during training (positions in rad and speeds in rad/s mixed, as in the
original code). Per phase: sqrt(mean of r_k^2 over the phase ticks) / R, i.e. one
RMSE over all ticks and channels of the phase. Smoothed curve: trailing moving
average over one gait period.

Usage: python -m hyqtools.hyq_metrics LOG_OR_DIR   prints the metrics recomputed from the log as JSON.
Exit status: 0 ok, 2 bad input.
"""
import argparse
import json
import math
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from hyqtools import firmware_params, hyq_log

URDF = hyq_log.REPO_ROOT / "sim_bridge" / "model" / "hyq.urdf"
# The firmware's fall criterion (firmware/safety.h), the same on every side.
FALL_Z_MIN = firmware_params.FALL_MIN_HEIGHT_M      # [m] trunk height below which the robot has fallen
FALL_ANGLE_MAX = firmware_params.FALL_MAX_TILT_RAD  # [rad] |roll| or |pitch| above which it has fallen
FMIN_HZ = 1.0           # spectrum bins below this are zeroed (drift, standing still)


# ----------------------------------------------------------------- kinematics
@dataclass
class LegGeometry:
    hip: np.ndarray     # (4, 3) HAA joint origins in the trunk frame [m], LF RF LH RH
    side: np.ndarray    # (4,) +1 left, -1 right
    d0: float           # HAA axis -> HFE axis [m]
    l1: float           # HFE -> KFE [m]
    l2: float           # KFE -> foot centre [m]


def leg_geometry(urdf=URDF):
    """Hip offsets and link lengths read from the URDF joint origins (never typed in)."""
    try:
        root = ET.parse(str(urdf)).getroot()
    except (OSError, ET.ParseError) as e:
        raise hyq_log.LogError("cannot read URDF %s: %s" % (urdf, e))
    joints = {j.get("name"): j for j in root.findall("joint")}

    def xyz(name):
        if name not in joints:
            raise hyq_log.LogError("URDF %s has no joint %s" % (urdf, name))
        o = joints[name].find("origin")
        return np.array([float(v) for v in o.get("xyz", "0 0 0").split()])

    legs = [l.lower() for l in hyq_log.LEGS]
    hip = np.array([xyz("%s_haa_joint" % l) for l in legs])
    d0 = [np.linalg.norm(xyz("%s_hfe_joint" % l)) for l in legs]
    l1 = [np.linalg.norm(xyz("%s_kfe_joint" % l)) for l in legs]
    l2 = [np.linalg.norm(xyz("%s_foot_joint" % l)) for l in legs]
    for name, v in (("d0", d0), ("l1", l1), ("l2", l2)):
        if np.ptp(v) > 1e-9:
            raise hyq_log.LogError("URDF %s: %s differs between legs" % (urdf, name))
    return LegGeometry(hip=hip, side=np.sign(hip[:, 1]), d0=float(d0[0]), l1=float(l1[0]), l2=float(l2[0]))


def foot_positions(q, geom):
    """(N, 12) joints -> (N, 4, 3) foot-sphere centres in the trunk frame (docs/reference/hyq.md §5)."""
    q = np.atleast_2d(np.asarray(q, dtype=np.float64)).reshape(-1, 4, 3)
    q0, q1, q2 = q[..., 0], q[..., 1], q[..., 2]
    a = geom.l1 * np.sin(q1) + geom.l2 * np.sin(q1 + q2)
    b = geom.l1 * np.cos(q1) + geom.l2 * np.cos(q1 + q2)
    L = geom.d0 + b
    p = np.stack([-a, -geom.side * np.sin(q0) * L, -np.cos(q0) * L], axis=-1)
    return p + geom.hip


def net_to_joints(y_pos, q_haa_from):
    """12-joint vectors with HFE/KFE from the 8 network positions and HAA from q_haa_from."""
    q = np.array(q_haa_from, dtype=np.float64, copy=True)
    q[:, list(hyq_log.NET_JOINT_INDEX)] = y_pos[:, :8]
    return q


def front_foot_heights(log, geom=None):
    """(pred, target): (N, 2) z of the LF and RF feet from the network output (HAA as
    commanded) and from the trot-generator target joints."""
    geom = geom or leg_geometry()
    q_pred = net_to_joints(log["y_pred"], log["q_des"])
    zp = foot_positions(q_pred, geom)[:, :2, 2]
    zt = foot_positions(log["q_target"], geom)[:, :2, 2]
    return zp, zt


# ----------------------------------------------------------------- NRMSE
def target_range(y_target, train_mask):
    """R = max - min over all 16 target channels during training (1 if undefined)."""
    y = y_target[train_mask] if np.any(train_mask) else y_target
    r = float(np.max(y) - np.min(y)) if y.size else 0.0
    return r if r > 0 else 1.0


def instantaneous_nrmse(y_target, y_pred, R):
    return np.sqrt(np.mean((np.asarray(y_target, np.float64) - y_pred) ** 2, axis=1)) / R


def moving_average(x, n):
    """Trailing moving average over n samples (shorter window at the start)."""
    x = np.asarray(x, dtype=np.float64)
    n = max(int(n), 1)
    c = np.concatenate([[0.0], np.cumsum(x)])
    idx = np.arange(1, len(x) + 1)
    lo = np.maximum(idx - n, 0)
    return (c[idx] - c[lo]) / (idx - lo)


def phase_nrmse(r_inst, phase):
    """{train, closing, test}: sqrt(mean r_k^2) over the phase, None if the phase is empty."""
    out = {}
    for k, name in enumerate(hyq_log.PHASES):
        m = phase == k
        out[name] = float(np.sqrt(np.mean(r_inst[m] ** 2))) if np.any(m) else None
    return out


# ----------------------------------------------------------------- gait frequency and phase
def gait_frequency(x, fs, fmin=FMIN_HZ):
    """Dominant frequency [Hz] of x (N,) or (N, k): Blackman-Harris window, rfft (zero
    padded 8x), magnitude averaged over columns, bins < fmin zeroed, argmax refined
    by a parabola through log|X| (original code's method). None if x is too short."""
    from scipy.signal.windows import blackmanharris  # scipy.signal is slow to import: only when used
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 1:
        x = x[:, None]
    n = x.shape[0]
    if n < 16:
        return None
    x = x - x.mean(axis=0)
    w = blackmanharris(n)[:, None]
    nfft = 1 << int(math.ceil(math.log2(8 * n)))
    mag = np.abs(np.fft.rfft(x * w, n=nfft, axis=0)).mean(axis=1)
    freqs = np.fft.rfftfreq(nfft, 1.0 / fs)
    mag[freqs < fmin] = 0.0
    k = int(np.argmax(mag))
    if mag[k] <= 0:
        return None
    if 0 < k < len(mag) - 1 and mag[k - 1] > 0 and mag[k + 1] > 0:
        a, b, c = np.log(mag[k - 1]), np.log(mag[k]), np.log(mag[k + 1])
        den = a - 2 * b + c
        k = k + (0.5 * (a - c) / den if den != 0 else 0.0)
    return float(k * fs / nfft)


def contact_frequency(stance, t):
    """Gait frequency [Hz] by counting touchdowns (0 -> 1 edges) per leg; None if < 2."""
    stance = np.asarray(stance) > 0
    rates = []
    for leg in range(stance.shape[1]):
        td = np.flatnonzero(~stance[:-1, leg] & stance[1:, leg]) + 1
        if len(td) >= 2 and t[td[-1]] > t[td[0]]:
            rates.append((len(td) - 1) / (t[td[-1]] - t[td[0]]))
    return float(np.mean(rates)) if rates else None


def _narrowband(x, fs, f0):
    """x band-passed to [0.5 f0, 1.5 f0] by FFT masking (keeps the gait fundamental only)."""
    x = np.asarray(x, np.float64) - np.mean(x)
    X = np.fft.rfft(x)
    f = np.fft.rfftfreq(len(x), 1.0 / fs)
    X[(f < 0.5 * f0) | (f > 1.5 * f0)] = 0
    return np.fft.irfft(X, n=len(x))


def phase_difference(z_pred, z_target, fs, f0=None):
    """Unwrapped phase of z_pred minus phase of z_target [rad] over time (Hilbert
    transform of the gait-fundamental band). Negative and falling = the prediction
    falls behind the target."""
    from scipy.signal import hilbert
    f0 = f0 or gait_frequency(z_target, fs)
    if f0 is None:
        return None
    ap = hilbert(_narrowband(z_pred, fs, f0))
    at = hilbert(_narrowband(z_target, fs, f0))
    return np.unwrap(np.angle(ap * np.conj(at)))


def phase_drift(z_pred, z_target, fs, f0=None):
    """Change of the predicted-minus-target phase [rad] from the first to the last gait
    period of the window (each averaged over one period; one period trimmed at both
    ends against Hilbert edge effects). (drift, mean lag) or (None, None)."""
    f0 = f0 or gait_frequency(z_target, fs)
    if f0 is None:
        return None, None
    per = int(round(fs / f0))
    if len(z_pred) < 4 * per:
        return None, None
    d = phase_difference(z_pred, z_target, fs, f0)[per:-per]
    return float(np.mean(d[-per:]) - np.mean(d[:per])), float(np.mean(d))


# ----------------------------------------------------------------- falls
def detect_fall(t, trunk_pos, trunk_rpy, z_min=FALL_Z_MIN, angle_max=FALL_ANGLE_MAX):
    """(fell, time of the first tick with trunk z < z_min or |roll|/|pitch| > angle_max)."""
    bad = (trunk_pos[:, 2] < z_min) | (np.abs(trunk_rpy[:, 0]) > angle_max) | (np.abs(trunk_rpy[:, 1]) > angle_max)
    if not np.any(bad):
        return False, None
    return True, float(t[int(np.argmax(bad))])


# ----------------------------------------------------------------- whole trial
def phase_bounds(log):
    """{phase: [t0, t1]} from the per-tick phase field (None for an absent phase)."""
    out = {}
    for k, name in enumerate(hyq_log.PHASES):
        m = log["phase"] == k
        out[name] = [float(log.t[m][0]), float(log.t[m][-1])] if np.any(m) else None
    return out


def gait_period_ticks(log, fs=hyq_log.TICK_HZ):
    f = (log.summary or {}).get("gait", {}).get("target_freq_hz") if log.summary else None
    f = f or contact_frequency(log["stance_pse"], log.t) or 1.6
    return max(int(round(fs / f)), 1)


def trial_metrics(log, fs=hyq_log.TICK_HZ, geom=None):
    """The summary's result fields recomputed from the log alone."""
    if log.n_ticks == 0:
        raise hyq_log.LogError("%s has no ticks" % log.path)
    t = log.t
    fell, t_fall = detect_fall(t, log["trunk_pos"], log["trunk_rpy"])
    res = {"ticks": log.n_ticks, "duration_s": float(t[-1] - t[0]) + 1.0 / fs,
           "fell": fell, "fall_time_s": t_fall, "phases": phase_bounds(log)}
    geom = geom or leg_geometry()
    zt_all = foot_positions(log["q_target"], geom)[:, :, 2]
    res["gait"] = {"target_freq_hz": gait_frequency(zt_all, fs), "test_freq_hz": None, "phase_drift_rad": None,
                   "phase_lag_rad": None}
    test = log["phase"] == 2
    alive = t < t_fall if fell else np.ones_like(test)
    if log.has_network:
        y_t = log.y_target()
        R = target_range(y_t, log["phase"] == 0)
        r = instantaneous_nrmse(y_t, log["y_pred"], R)
        res["nrmse_range"] = R
        res["nrmse"] = phase_nrmse(r, log["phase"])
        m = test & alive
        if m.sum() > 16:
            res["gait"]["test_freq_hz"] = gait_frequency(log["grf"][m], fs)
            zp, zt = front_foot_heights(log, geom)
            # LF and RF are in antiphase: take each foot's drift, then their mean.
            per_foot = [phase_drift(zp[m, i], zt[m, i], fs) for i in range(2)]
            if all(d is not None for d, _ in per_foot):
                res["gait"]["phase_drift_rad"] = float(np.mean([d for d, _ in per_foot]))
                res["gait"]["phase_lag_rad"] = float(np.mean([lag for _, lag in per_foot]))
    else:
        res["nrmse"] = {p: None for p in hyq_log.PHASES}
        res["gait"]["test_freq_hz"] = gait_frequency(log["grf"][alive], fs)
    return res


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m hyqtools.hyq_metrics", description=__doc__.split("\n")[0])
    ap.add_argument("log", help="trial log (.lcmlog) or trial dir")
    args = ap.parse_args(argv)
    try:
        log = hyq_log.load_trial(args.log)
        res = trial_metrics(log)
    except hyq_log.LogError as e:
        sys.stderr.write("hyq_metrics: error: %s\n" % e)
        return 2
    if log.truncated or not log.complete:
        res["log_status"] = log.status_line()
    print(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
