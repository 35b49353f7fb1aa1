"""hyq_metrics on signals with known answers."""
import math

import numpy as np
import pytest

import tools_synth
from tools_synth import hyq_log, hyq_metrics as hm

tools_synth.ensure_lcm_types()
FS = hyq_log.TICK_HZ


@pytest.mark.parametrize("f", [1.6, 1.43, 1.72, 2.0])
def test_frequency_of_a_trot_like_force_pattern(f):
    """Half-wave contact pattern (rich in harmonics) plus noise: the fundamental is found."""
    t = np.arange(0, 20, 1 / FS)
    rng = np.random.default_rng(0)
    grf = np.stack([200 * (np.mod(f * t + ph, 1) < 0.6) for ph in (0, 0.5, 0.5, 0)], axis=1)
    grf = grf + 5 * rng.standard_normal(grf.shape)
    assert hm.gait_frequency(grf, FS) == pytest.approx(f, abs=0.01)


def test_frequency_ignores_bins_below_1hz():
    t = np.arange(0, 20, 1 / FS)
    x = 5 * np.sin(2 * np.pi * 0.3 * t) + np.sin(2 * np.pi * 1.6 * t)   # strong slow drift
    assert hm.gait_frequency(x, FS) == pytest.approx(1.6, abs=0.01)


def test_contact_counting_frequency():
    t = np.arange(0, 10, 1 / FS)
    st = np.stack([np.mod(1.6 * t + ph, 1) < 0.6 for ph in (0, 0.5, 0.5, 0)], axis=1)
    assert hm.contact_frequency(st, t) == pytest.approx(1.6, abs=0.01)


def test_known_phase_drift():
    """Prediction 2 % slower over 20 s: drift = -2 pi f 0.02 (time between the first and
    last averaged periods after trimming one period at each end)."""
    f, ratio, T = 1.6, 0.98, 20.0
    t = np.arange(0, T, 1 / FS)
    zt = np.maximum(0, np.sin(2 * np.pi * f * t))
    zp = np.maximum(0, np.sin(2 * np.pi * f * ratio * t))
    drift, _ = hm.phase_drift(zp, zt, FS, f)
    per = round(FS / f) / FS
    expected = -2 * np.pi * f * (1 - ratio) * (T - 3 * per)
    assert drift == pytest.approx(expected, rel=0.03)


def test_constant_lag_has_no_drift():
    t = np.arange(0, 10, 1 / FS)
    zt, zp = np.sin(2 * np.pi * 1.6 * t), np.sin(2 * np.pi * 1.6 * t - 0.4)
    drift, lag = hm.phase_drift(zp, zt, FS)
    assert abs(drift) < 0.02 and lag == pytest.approx(-0.4, abs=0.02)


def test_nrmse_of_known_errors():
    n = 1000
    y_t = np.zeros((n, 16))
    y_t[:, 0] = np.linspace(0, 2, n)           # other channels 0: R = max of channel 0 in training
    phase = np.repeat([0, 1, 2], [400, 300, 300]).astype(np.int8)
    R = hm.target_range(y_t, phase == 0)
    assert R == pytest.approx(2 * 399 / 999, rel=1e-9)   # training ticks only
    err = np.zeros((n, 16))
    err[phase == 1, :] = 0.1                   # 0.1 on every channel -> r = 0.1 / R
    err[phase == 2, :8] = 0.3                  # 0.3 on half the channels -> r = 0.3 / sqrt(2) / R
    r = hm.instantaneous_nrmse(y_t, y_t + err, R)
    ph = hm.phase_nrmse(r, phase)
    assert ph["train"] == 0.0
    assert ph["closing"] == pytest.approx(0.1 / R)
    assert ph["test"] == pytest.approx(0.3 / math.sqrt(2) / R)
    assert hm.phase_nrmse(r, np.zeros(n, np.int8))["test"] is None


def test_moving_average_is_trailing():
    x = np.r_[np.zeros(10), np.ones(10)]
    m = hm.moving_average(x, 5)
    assert m[9] == 0 and m[12] == pytest.approx(3 / 5) and m[14] == 1 and m[0] == 0


@pytest.mark.parametrize("z,roll,pitch,fell", [
    (0.60, 0.0, 0.0, False), (0.30, 0.0, 0.0, True), (0.60, 0.9, 0.0, True),
    (0.60, 0.0, -0.85, True), (0.36, 0.79, -0.79, False)])
def test_fall_detection(z, roll, pitch, fell):
    t = np.arange(500) / FS
    pos = np.tile([0, 0, 0.6], (500, 1))
    rpy = np.zeros((500, 3))
    pos[300:, 2], rpy[300:, 0], rpy[300:, 1] = z, roll, pitch
    got, tf = hm.detect_fall(t, pos, rpy)
    assert got is fell
    assert (tf == pytest.approx(t[300])) if fell else tf is None


def test_fk_reads_urdf_and_matches_reference_pose():
    g = hm.leg_geometry()
    assert (g.d0, g.l1, g.l2) == pytest.approx((0.08, 0.35, 0.346))
    stand = [-0.2, 0.75, -1.5] * 2 + [-0.2, -0.75, 1.5] * 2     # docs/reference/hyq.md §5 check values
    p = hm.foot_positions(stand, g)[0]
    np.testing.assert_allclose(np.abs(p), np.tile([0.3708, 0.3241, 0.5775], (4, 1)), atol=1e-4)
    np.testing.assert_allclose(p[:, 1] > 0, [True, False, True, False])
    assert hm.foot_positions(np.zeros(12), g)[0, :, 2] == pytest.approx(-0.776)


def test_trial_metrics_recover_synthetic_truth(tmp_path):
    truth = tools_synth.synth_trial(tmp_path, stance="rse", test_freq_ratio=0.95, fall_at=13.0,
                                    t_train=4, t_closing=2, t_test=8)
    m = hm.trial_metrics(hyq_log.load_trial(tmp_path))
    assert m["fell"] and m["fall_time_s"] == pytest.approx(truth["fall_time_s"])
    assert m["gait"]["target_freq_hz"] == pytest.approx(1.6, abs=0.01)
    assert m["gait"]["test_freq_hz"] == pytest.approx(1.6 * 0.95, abs=0.02)
    assert m["gait"]["phase_drift_rad"] < -0.5           # prediction falls behind
    for p in ("train", "closing", "test"):
        assert m["nrmse"][p] == pytest.approx(truth["nrmse"][p], rel=1e-4)
