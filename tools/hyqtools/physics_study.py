#!/usr/bin/env python3
"""Convergence study of the simulator's physics step and QuickStep iterations.

  python -m hyqtools.physics_study --out=DIR [--rule=1|2] [--settings=DT:ITERS,...] [--seeds=1-20]
              [--stance=pse,rse] [--speeds=0,0.25] [--jobs=N] [--ctrl=PATH] [-- CTRL-OPTIONS]

Runs the default 180 s trial (./hyq_ctrl --hal=ode) for every setting x arm x
speed x seed through hyqtools.campaign's executor, then compares each setting
with the reference (the first one, the finest: the smallest step and the most
iterations) per arm and speed against the tolerances of docs/simulator.md
("Physics step: the convergence study"), fixed before each study was run:
rule 1 (study 1) the fixed tolerances alone; rule 2 (study 2) each of those
tolerances or the seed-noise allowance of the reference's median, whichever is
larger (docs/simulator.md says why the rule was revised and when).
Writes DIR/results.csv (one row per trial), DIR/study.json and DIR/table.md (the
table docs/simulator.md keeps).  The cheapest setting that meets every
tolerance in every cell is named at the end.

Exit status: 0 study ran (whatever it found), 2 bad option, 130 interrupted.
"""
import argparse
import csv
import json
import math
import os
import random
import sys
import time
from pathlib import Path

from hyqtools import campaign
from hyqtools.paths import REPO_ROOT

DEFAULT_SETTINGS = "0.0005:10,0.001:6,0.002:6,0.002:4"

# The tolerances, written down before the study ran (docs/simulator.md says the
# same in words).  Per arm and speed, candidate vs reference over the same seeds:
TOL_FALL_SAME_MIN = 0.95        # fall outcome identical in >= 95 % of seeds (19/20)
TOL_NRMSE_REL = 0.10            # |median NRMSE (each phase) - reference| < 10 % of the reference
TOL_FREQ_HZ = 0.01              # |median test frequency - reference| < 0.01 Hz
TOL_DRIFT_RAD = 0.10            # |median phase drift - reference| < 0.1 rad
TOL_GRF_REL = 0.05              # |median stance GRF - reference| < 5 %
TOL_SLIP_REL, TOL_SLIP_ABS = 0.25, 1.0   # |median foot slip - reference| < max(25 %, 1 mm/s)

# Rule 2 (study 2), written down after study 1 and before study 2 ran: a median
# that 20 seeds cannot pin down cannot be held to a tolerance tighter than its
# own noise.  Each comparison of medians passes within the fixed tolerance above
# or within NOISE_Z * sqrt(2) * SE, whichever is larger, where SE is the
# bootstrap standard error (seeds resampled) of the reference cell's median:
# the 95 % spread of the difference of two medians over independent seed sets.
NOISE_Z = 1.96
NOISE_BOOT = 2000
NOISE_BOOT_SEED = 20261216
RULES = (1, 2)

PHASES = ("train", "closing", "test")
FIELDS = ("dt", "iters", "stance", "speed", "seed", "status", "fell", "fall_time_s",
          "nrmse_train", "nrmse_closing", "nrmse_test", "test_freq_hz", "phase_slip_final_rad",
          "stance_grf_n", "foot_slip_mm_s", "wall_s", "dir")


def parse_settings(text):
    out = []
    for part in text.split(","):
        try:
            dt, it = part.split(":")
            dt, it = float(dt), int(it)
        except ValueError:
            raise campaign.UsageError("bad setting %r: expected DT:ITERS, e.g. 0.002:4" % part)
        if not (dt > 0 and it >= 1):
            raise campaign.UsageError("bad setting %r: DT > 0, ITERS >= 1" % part)
        out.append((dt, it))
    if len(out) < 2:
        raise campaign.UsageError("--settings needs the reference and at least one candidate")
    return list(dict.fromkeys(out))


def setting_name(dt, it):
    return "dt%gms-it%d" % (dt * 1e3, it)


def read_row(spec, base):
    """base: the campaign executor's row; adds what the study compares from summary.json."""
    row = {k: base.get(k) for k in ("stance", "seed", "speed", "status", "fell", "fall_time_s", "wall_s", "dir")}
    row.update(dt=spec["dt"], iters=spec["iters"])
    try:
        with open(os.path.join(spec["dir"], "summary.json")) as f:
            s = json.load(f)
    except (OSError, ValueError):
        return row
    nr, gait = s.get("nrmse") or {}, s.get("gait") or {}
    for p in PHASES:
        row["nrmse_" + p] = nr.get(p)
    row.update(test_freq_hz=gait.get("test_freq_hz"), phase_slip_final_rad=gait.get("phase_slip_final_rad"),
               stance_grf_n=gait.get("stance_grf_mean_n"), foot_slip_mm_s=gait.get("foot_slip_mm_s"))
    return row


def median(vals):
    v = sorted(x for x in vals if x is not None and math.isfinite(x))
    if not v:
        return None
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def noise_allowance(vals):
    """NOISE_Z * sqrt(2) * the bootstrap standard error of the median of vals
    (the reference cell's values over its seeds); None if fewer than 2."""
    v = [x for x in vals if x is not None and math.isfinite(x)]
    if len(v) < 2:
        return None
    rng = random.Random(NOISE_BOOT_SEED)
    meds = [median(rng.choices(v, k=len(v))) for _ in range(NOISE_BOOT)]
    mean = sum(meds) / len(meds)
    se = math.sqrt(sum((m - mean) ** 2 for m in meds) / (len(meds) - 1))
    return NOISE_Z * math.sqrt(2.0) * se


def compare_cell(cand, ref, rule=2):
    """cand, ref: rows of one arm and speed, any order.  -> dict of figures and checks.
    rule 1: the fixed tolerances; rule 2: each or the reference's noise allowance."""
    by_seed = {r["seed"]: r for r in ref}
    pairs = [(c, by_seed[c["seed"]]) for c in cand if c["seed"] in by_seed]
    same = sum(bool(c.get("fell")) == bool(r.get("fell")) for c, r in pairs)
    out = {"seeds": len(pairs), "fell": sum(bool(c.get("fell")) for c, _ in pairs),
           "fell_ref": sum(bool(r.get("fell")) for _, r in pairs), "fall_same": same}
    checks = {"fall": len(pairs) > 0 and same >= math.ceil(TOL_FALL_SAME_MIN * len(pairs))}

    def med(rows, key):
        return median(r.get(key) for r in rows)

    def rel(key, tol, floor=0.0):
        a, b = med(cand, key), med(ref, key)
        out[key] = a
        out[key + "_ref"] = b
        if a is None or b is None:
            checks[key] = a is None and b is None
            return
        d = a - b
        out[key + "_diff"] = d
        allow = max(tol * abs(b), floor)
        if rule >= 2:
            noise = noise_allowance([r.get(key) for r in ref])
            out[key + "_noise"] = noise
            allow = max(allow, noise or 0.0)
        out[key + "_allow"] = allow
        checks[key] = abs(d) < allow

    for p in PHASES:
        rel("nrmse_" + p, TOL_NRMSE_REL)
    rel("test_freq_hz", 0.0, TOL_FREQ_HZ)
    rel("phase_slip_final_rad", 0.0, TOL_DRIFT_RAD)
    rel("stance_grf_n", TOL_GRF_REL)
    rel("foot_slip_mm_s", TOL_SLIP_REL, TOL_SLIP_ABS)
    out["checks"] = checks
    out["pass"] = all(checks.values())
    return out


def noise_cell(a, b):
    """The same medians between two disjoint seed sets of one setting (the
    reference's odd and even seeds): how far medians move by the seeds alone.
    Shown beside the table; not part of the decision."""
    out = {}
    for key in ["nrmse_" + p for p in PHASES] + ["test_freq_hz", "phase_slip_final_rad", "stance_grf_n", "foot_slip_mm_s"]:
        x, y = median(r.get(key) for r in a), median(r.get(key) for r in b)
        out[key] = None if x is None or y is None else x - y
    return out


def _f(x, spec):
    return "-" if x is None else spec % x


def allowance_rows(settings, cells):
    """Rule 2's allowance per cell (the same for every candidate: it is the reference's)."""
    first = cells[setting_name(*settings[1])]
    L = ["Allowance per cell (rule 2: max(fixed tolerance, %.2f * sqrt(2) * bootstrap SE of the reference median)):"
         % NOISE_Z, "",
         "| arm | speed | NRMSE train / closing / test | freq Hz | phase slip rad | stance GRF N | slip mm/s |",
         "|---|---|---|---|---|---|---|"]
    for key, c in first.items():
        arm, speed = key.split("@")
        L.append("| %s | %s | %s | %s | %s | %s | %s |" % (
            arm.upper(), speed, " / ".join(_f(c.get("nrmse_" + p + "_allow"), "%.4f") for p in PHASES),
            _f(c.get("test_freq_hz_allow"), "%.3f"), _f(c.get("phase_slip_final_rad_allow"), "%.3f"),
            _f(c.get("stance_grf_n_allow"), "%.1f"), _f(c.get("foot_slip_mm_s_allow"), "%.2f")))
    return L + [""]


def table_md(settings, cells, noise, cpu, rule=2):
    head = ("| setting | arm | speed | fell (ref) | fall same | NRMSE train / closing / test (ref) | "
            "freq Hz (ref) | phase slip rad (ref) | stance GRF N (ref) | slip mm/s (ref) | pass |")
    L = [head, "|" + "---|" * (head.count("|") - 1)]
    for (dt, it) in settings[1:]:
        for key, c in cells[setting_name(dt, it)].items():
            arm, speed = key.split("@")
            fails = [k for k, ok in c["checks"].items() if not ok]
            L.append("| %s | %s | %s | %d (%d) | %d/%d | %s (%s) | %s (%s) | %s (%s) | %s (%s) | %s (%s) | %s |" % (
                setting_name(dt, it), arm.upper(), speed, c["fell"], c["fell_ref"], c["fall_same"], c["seeds"],
                " / ".join(_f(c.get("nrmse_" + p), "%.4f") for p in PHASES),
                " / ".join(_f(c.get("nrmse_" + p + "_ref"), "%.4f") for p in PHASES),
                _f(c.get("test_freq_hz"), "%.3f"), _f(c.get("test_freq_hz_ref"), "%.3f"),
                _f(c.get("phase_slip_final_rad"), "%.3f"), _f(c.get("phase_slip_final_rad_ref"), "%.3f"),
                _f(c.get("stance_grf_n"), "%.1f"), _f(c.get("stance_grf_n_ref"), "%.1f"),
                _f(c.get("foot_slip_mm_s"), "%.2f"), _f(c.get("foot_slip_mm_s_ref"), "%.2f"),
                "yes" if c["pass"] else "no: " + ", ".join(fails)))
    L.append("")
    if rule >= 2:
        L += allowance_rows(settings, cells)
    L.append("Seeds alone (the reference, odd minus even seeds; not part of the decision):")
    L.append("")
    L.append("| arm | speed | NRMSE train / closing / test | freq Hz | phase slip rad | stance GRF N | slip mm/s |")
    L.append("|---|---|---|---|---|---|---|")
    for key, c in noise.items():
        arm, speed = key.split("@")
        L.append("| %s | %s | %s | %s | %s | %s | %s |" % (
            arm.upper(), speed, " / ".join(_f(c["nrmse_" + p], "%+.4f") for p in PHASES),
            _f(c["test_freq_hz"], "%+.3f"), _f(c["phase_slip_final_rad"], "%+.3f"), _f(c["stance_grf_n"], "%+.1f"),
            _f(c["foot_slip_mm_s"], "%+.2f")))
    L.append("")
    L.append("Wall per trial (median over the setting's trials, jobs in parallel on this machine): " + ", ".join(
        "%s %.2f s" % (k, v) for k, v in cpu.items()))
    return "\n".join(L) + "\n"


def build_parser():
    ap = argparse.ArgumentParser(prog="python -m hyqtools.physics_study", description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.split("\n")[2:]))
    ap.add_argument("--out", required=True, help="study dir (created)")
    ap.add_argument("--rule", type=int, choices=RULES, default=2,
                    help="decision rule: 1 the fixed tolerances (study 1), 2 each or the seed-noise allowance (default 2)")
    ap.add_argument("--settings", default=DEFAULT_SETTINGS,
                    help="DT:ITERS,... the reference (finest) first (default %s)" % DEFAULT_SETTINGS)
    ap.add_argument("--seeds", default="1-20", help="seeds (default 1-20)")
    ap.add_argument("--stance", default="pse,rse", help="arms (default pse,rse)")
    ap.add_argument("--speeds", default="0,0.25", help="treadmill speeds [m/s] (default 0,0.25)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel trials (default: cores)")
    ap.add_argument("--ctrl", default=str(REPO_ROOT / "hyq_ctrl"), help="trial program (default ./hyq_ctrl)")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds before a trial is killed")
    return ap


def main(argv=None):
    argv, extra = campaign.split_ctrl_options(argv)
    ap = build_parser()
    a = ap.parse_args(argv)
    try:
        settings = parse_settings(a.settings)
        seeds = campaign.parse_int_list(a.seeds, "--seeds")
        stances = campaign.parse_stances(a.stance)
        speeds = campaign.parse_float_list(a.speeds, "--speeds")
        if a.jobs < 1:
            raise campaign.UsageError("--jobs must be at least 1")
        if not os.access(a.ctrl, os.X_OK):
            raise campaign.UsageError("trial program %s is missing (build it: make sim)" % a.ctrl)
    except campaign.UsageError as e:
        ap.error(str(e))
    from hyqtools.hyq_progress import Progress
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = []
    # The reference's trials first: they are the longest, and the pool then ends on short ones.
    for dt, it in settings:
        for spec in campaign.expand_grid(stances, seeds, speeds, [None], out / setting_name(dt, it)):
            spec.update(dt=dt, iters=it)
            cmd = campaign.trial_command(a.ctrl, spec, ["--physics-dt=%g" % dt, "--quickstep-iters=%d" % it] + extra)
            jobs.append((spec, cmd))
    t0 = time.monotonic()
    try:
        with Progress(len(jobs), "trials") as bar:
            base = campaign.run_local(jobs, a.jobs, a.timeout, bar)
    except KeyboardInterrupt:
        return 130
    wall = time.monotonic() - t0
    rows = [read_row(spec, b) for (spec, _), b in zip(jobs, base)]
    with open(out / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: "" if r.get(k) is None else r.get(k) for k in FIELDS})

    def rows_of(dt, it):
        return [r for r in rows if r["dt"] == dt and r["iters"] == it]

    ref = rows_of(*settings[0])
    cells, verdict, cpu = {}, {}, {}
    for dt, it in settings:
        name = setting_name(dt, it)
        cpu[name] = median(r.get("wall_s") for r in rows_of(dt, it)) or float("nan")
        if (dt, it) == settings[0]:
            continue
        cells[name] = {}
        for st in stances:
            for v in speeds:
                sel = lambda rr: [r for r in rr if r["stance"] == st and r["speed"] == v]  # noqa: E731
                cells[name]["%s@%g" % (st, v)] = compare_cell(sel(rows_of(dt, it)), sel(ref), a.rule)
        verdict[name] = all(c["pass"] for c in cells[name].values())
    noise = {}
    for st in stances:
        for v in speeds:
            cell = [r for r in ref if r["stance"] == st and r["speed"] == v]
            noise["%s@%g" % (st, v)] = noise_cell([r for r in cell if r["seed"] % 2], [r for r in cell if not r["seed"] % 2])
    passing = [n for n, ok in verdict.items() if ok]
    cheapest = min(passing, key=lambda n: cpu[n]) if passing else None
    table = table_md(settings, cells, noise, cpu, a.rule)
    (out / "table.md").write_text(table)
    (out / "study.json").write_text(json.dumps({
        "rule": a.rule, "settings": settings, "reference": setting_name(*settings[0]), "seeds": seeds, "stances": stances,
        "speeds": speeds, "extra_args": extra, "wall_s": round(wall, 1), "trials": len(rows),
        "cpu_per_trial_s": cpu, "cells": cells, "seed_noise": noise, "pass": verdict, "cheapest_passing": cheapest,
        "tolerances": {"fall_same_min": TOL_FALL_SAME_MIN, "nrmse_rel": TOL_NRMSE_REL, "freq_hz": TOL_FREQ_HZ,
                       "drift_rad": TOL_DRIFT_RAD, "grf_rel": TOL_GRF_REL, "slip_rel": TOL_SLIP_REL,
                       "slip_abs_mm_s": TOL_SLIP_ABS, "noise_z": NOISE_Z if a.rule >= 2 else None,
                       "noise_boot": NOISE_BOOT, "noise_boot_seed": NOISE_BOOT_SEED}}, indent=1))
    sys.stdout.write(table)
    sys.stdout.write("cheapest setting within the tolerances: %s (%d trials in %.0f s)\n"
                     % (cheapest or "none", len(rows), wall))
    return 0


if __name__ == "__main__":
    sys.exit(main())
