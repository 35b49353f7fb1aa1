#!/usr/bin/env python3
"""Run a grid of HyQ trials (stance x seeds x speeds x delays) and tabulate them.

  python -m hyqtools.campaign --stance=pse,rse --seeds=1-6 [--speeds=0,0.25] [--delays=K,...]
              --out=DIR [--jobs=N] [--ctrl=PATH] [--timeout=S] [--plots]
              [--executor=local|dask --scheduler=tcp://HOST:PORT] [--sweep] [--condition=NAME] [-- CTRL-OPTIONS]

Each trial runs
  CTRL --hal=ode --stance=S --seed=N --speed=V --delay-ticks=K \\
       --out=DIR/<stance>-s<seed>-v<speed>-d<delay> --no-plots --quiet [CTRL-OPTIONS]
(--delay-ticks is left out, and the dir ends in -ddef, when --delays is not given).
Outputs in DIR: results.csv (one row per trial, crashed and timed-out trials
included), summary.md (trials that held the gait per arm, Fisher exact test,
per-speed / per-delay breakdowns), campaign.json (wall time, throughput); with
--plots also nrmse.png (all trials, paper Fig. 6) and success_rate.png (when the
grid has several delays; --sweep draws it unasked).  Without them nothing but
the trials costs time: neither scipy nor matplotlib is imported.  --sweep is the
robustness study: >= 20 seeds per arm over >= 2 delays
(defaults --seeds=1-20 --delays=0,5,10,15,20,25 when those are not given).
With the dask executor the workers must see the same file system (CTRL and DIR).

Exit status: 0 campaign ran (whatever the trials did), 2 bad option, 130 interrupted.
"""
import argparse
import csv
import json
import math
import os
import sys
import time
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from hyqtools import campaign_stats, firmware_params
from hyqtools.paths import REPO_ROOT

STANCES = ("pse", "rse")
ARM_COLORS = {"pse": "tab:green", "rse": "tab:red"}
ARM_STYLES = {"pse": "-.", "rse": "-"}
CSV_FIELDS = ("condition", "stance", "seed", "speed", "delay_ticks", "status", "fell", "fall_time_s", "lost_gait",
              "failed", "nrmse_test", "test_freq_hz", "phase_slip_max_rad", "phase_slip_final_rad",
              "phase_slip_slope_rad_s", "net_seed", "friction_mu", "contact_stiffness_n_m", "returncode", "wall_s",
              "dir")
# what a trial's summary.json gives a row: column -> (object, key)
SUMMARY_COLUMNS = {"fell": (None, "fell"), "fall_time_s": (None, "fall_time_s"), "nrmse_test": ("nrmse", "test"),
                   "test_freq_hz": ("gait", "test_freq_hz"), "lost_gait": ("gait", "lost_gait"),
                   "phase_slip_max_rad": ("gait", "phase_slip_max_rad"),
                   "phase_slip_final_rad": ("gait", "phase_slip_final_rad"),
                   "phase_slip_slope_rad_s": ("gait", "phase_slip_slope_rad_s"), "net_seed": ("world", "net_seed"),
                   "friction_mu": ("world", "friction_mu"), "contact_stiffness_n_m": ("world", "contact_stiffness_n_m")}
SWEEP_MIN_SEEDS = 20
SWEEP_DEFAULT_SEEDS = "1-20"
SWEEP_DEFAULT_DELAYS = "0,5,10,15,20,25"


class UsageError(Exception):
    pass


# ----------------------------------------------------------------- grid
def parse_int_list(text, what):
    """'1-6,9,12-13' -> [1, 2, 3, 4, 5, 6, 9, 12, 13] (order kept, duplicates dropped)."""
    out = []
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            raise UsageError("empty item in %s %r" % (what, text))
        try:
            if "-" in part:
                a, b = part.split("-", 1)
                lo, hi = int(a), int(b)
                if hi < lo:
                    raise UsageError("%s range %r goes backwards" % (what, part))
                out += list(range(lo, hi + 1))
            else:
                out.append(int(part))
        except (ValueError, TypeError):
            raise UsageError("bad %s %r: expected integers or ranges like 1-6" % (what, part))
    if any(v < 0 for v in out):
        raise UsageError("%s must not be negative" % what)
    return list(dict.fromkeys(out))


def parse_float_list(text, what):
    try:
        vals = [float(p) for p in str(text).split(",")]
    except ValueError:
        raise UsageError("bad %s %r: expected numbers separated by commas" % (what, text))
    if any(not math.isfinite(v) for v in vals):
        raise UsageError("%s must be finite" % what)
    return list(dict.fromkeys(vals))


def parse_stances(text):
    vals = [s.strip().lower() for s in str(text).split(",")]
    bad = [s for s in vals if s not in STANCES]
    if bad:
        raise UsageError("bad --stance %r: choose from %s" % (",".join(bad), ",".join(STANCES)))
    return list(dict.fromkeys(vals))


def trial_dirname(stance, seed, speed, delay):
    return "%s-s%d-v%g-d%s" % (stance, seed, speed, "def" if delay is None else delay)


def expand_grid(stances, seeds, speeds, delays, out_dir, condition=""):
    """One spec dict per trial, arms outermost so each arm's trials are contiguous."""
    specs = []
    for st in stances:
        for d in delays:
            for v in speeds:
                for s in seeds:
                    specs.append({"condition": condition, "stance": st, "seed": s, "speed": v, "delay": d,
                                  "dir": str(Path(out_dir).resolve() / trial_dirname(st, s, v, d))})
    return specs


def trial_command(ctrl, spec, extra):
    cmd = [str(ctrl), "--hal=ode", "--stance=%s" % spec["stance"], "--seed=%d" % spec["seed"],
           "--speed=%g" % spec["speed"]]
    if spec["delay"] is not None:
        cmd.append("--delay-ticks=%d" % spec["delay"])
    return cmd + ["--out=%s" % spec["dir"], "--no-plots", "--quiet"] + list(extra)


# ----------------------------------------------------------------- one trial (runs on a worker)
def run_trial(spec, cmd, timeout):
    """Run one trial program; never raises for trial failures. Returns a results row.
    Self-contained (imports inside) so dask can ship it to a worker."""
    import json as _json
    import os as _os
    import signal as _signal
    import subprocess as _sp
    import time as _time
    row = {"condition": spec.get("condition", ""), "stance": spec["stance"], "seed": spec["seed"],
           "speed": spec["speed"], "delay_ticks": spec["delay"], "status": "crashed", "returncode": None,
           "wall_s": None, "dir": spec["dir"], "error": ""}
    _os.makedirs(spec["dir"], exist_ok=True)
    t0 = _time.monotonic()
    with open(_os.path.join(spec["dir"], "campaign_stdout.txt"), "wb") as fo, \
            open(_os.path.join(spec["dir"], "campaign_stderr.txt"), "wb") as fe:
        try:
            p = _sp.Popen(cmd, stdout=fo, stderr=fe, stdin=_sp.DEVNULL, start_new_session=True)
        except OSError as e:
            row["error"] = "cannot start: %s" % e
            return row
        try:
            row["returncode"] = p.wait(timeout=timeout)
        except _sp.TimeoutExpired:
            # The child runs in its own session: kill its whole group, nothing else.
            try:
                _os.killpg(p.pid, _signal.SIGKILL)
            except OSError:
                pass
            p.wait()
            row["status"], row["error"] = "timeout", "killed after %g s" % timeout
    row["wall_s"] = round(_time.monotonic() - t0, 3)
    if row["status"] == "timeout":
        return row
    summ = None
    try:
        with open(_os.path.join(spec["dir"], "summary.json")) as f:
            summ = _json.load(f)
    except (OSError, ValueError) as e:
        row["error"] = "no usable summary.json (%s)" % e.__class__.__name__
    if row["returncode"] != 0:
        row["error"] = ("exit status %s; " % row["returncode"]) + row["error"]
    if isinstance(summ, dict):
        for col, (obj, key) in SUMMARY_COLUMNS.items():
            src = summ if obj is None else (summ.get(obj) or {})
            row[col] = src.get(key)
        row["failed"] = bool(row.get("fell") or row.get("lost_gait")) if row.get("fell") is not None else None
        dist = summ.get("disturbance") or {}
        if row["delay_ticks"] is None:
            row["delay_ticks"] = dist.get("ticks")
        if row["returncode"] == 0:
            row["status"] = "interrupted" if summ.get("interrupted") else "ok"
    return row


# ----------------------------------------------------------------- executors
def run_local(jobs_list, jobs, timeout, bar):
    results = [None] * len(jobs_list)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futs = {pool.submit(run_trial, s, c, timeout): i for i, (s, c) in enumerate(jobs_list)}
        try:
            for f in as_completed(futs):
                i = futs[f]
                results[i] = f.result()
                bar.update(1, note=_note(results[i]))
        except KeyboardInterrupt:
            for f in futs:
                f.cancel()
            raise
    return results


def run_dask(jobs_list, scheduler, timeout, bar):
    from distributed import Client, as_completed as dask_completed
    try:
        client = Client(scheduler, timeout=15)
    except (OSError, TimeoutError) as e:
        raise UsageError("cannot reach dask scheduler %s: %s" % (scheduler, e))
    results = [None] * len(jobs_list)
    try:
        futs = [client.submit(run_trial, s, c, timeout, pure=False, key="hyq-trial-%d-%s" % (i, Path(s["dir"]).name))
                for i, (s, c) in enumerate(jobs_list)]
        index = {f.key: i for i, f in enumerate(futs)}
        for f in dask_completed(futs):
            i = index[f.key]
            try:
                results[i] = f.result()
            except Exception as e:  # a worker died or the task raised: record, never drop
                s = jobs_list[i][0]
                results[i] = {"condition": s.get("condition", ""), "stance": s["stance"], "seed": s["seed"],
                              "speed": s["speed"],
                              "delay_ticks": s["delay"], "status": "crashed", "dir": s["dir"],
                              "error": "dask: %s" % e}
            bar.update(1, note=_note(results[i]))
    finally:
        client.close()
    return results


def _note(row):
    return "%s %s" % (Path(row["dir"]).name, row["status"])


# ----------------------------------------------------------------- statistics and reports
def wilson(k, n, z=1.959963984540054):
    """Wilson score interval (lo, hi) of a binomial proportion k/n; (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, c - h), min(1.0, c + h)


def held(row):
    return row["status"] == "ok" and row.get("fell") is False


def arm_counts(rows):
    c = {"trials": len(rows), "completed": sum(r["status"] == "ok" for r in rows),
         "held": sum(held(r) for r in rows)}
    c["fell"] = sum(r["status"] == "ok" and r.get("fell") is True for r in rows)
    for st in ("crashed", "timeout", "interrupted"):
        c[st] = sum(r["status"] == st for r in rows)
    return c


def fisher(rows_by_arm):
    """Two-sided Fisher exact test, PSE vs RSE x held vs fell (completed trials)."""
    if not all(a in rows_by_arm for a in STANCES):
        return None
    table = []
    for a in STANCES:
        c = arm_counts(rows_by_arm[a])
        table.append([c["held"], c["completed"] - c["held"]])
    if sum(map(sum, table)) == 0:
        return None
    odds, p = campaign_stats.fisher_exact(table)
    return {"table": table, "odds_ratio": float(odds), "p_value": float(p)}


def _median(vals):
    v = sorted(x for x in vals if x is not None)
    if not v:
        return None
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def _fmt(x, spec="%.4g"):
    return "-" if x is None else spec % x


def _group(rows, key):
    out = {}
    for r in rows:
        out.setdefault(key(r), []).append(r)
    return out


def _arm_table(rows_by_arm, extra_key=None):
    head = "| arm |%s trials | completed | held the gait | fell | crashed | timeout | held rate [Wilson 95 %%] " \
           "| median NRMSE test | median test freq [Hz] |" % (" %s |" % extra_key[0] if extra_key else "")
    lines = [head, "|" + "---|" * (head.count("|") - 1)]
    for arm, rows in rows_by_arm.items():
        groups = _group(rows, extra_key[1]) if extra_key else {None: rows}
        for g in sorted(groups, key=lambda x: (x is None, x)):
            rr = groups[g]
            c = arm_counts(rr)
            lo, hi = wilson(c["held"], c["completed"])
            rate = "%d/%d [%.2f, %.2f]" % (c["held"], c["completed"], lo, hi) if c["completed"] else "-"
            lines.append("| %s |%s %d | %d | %d | %d | %d | %d | %s | %s | %s |" % (
                arm.upper(), (" %s |" % g) if extra_key else "", c["trials"], c["completed"], c["held"],
                c["fell"], c["crashed"], c["timeout"], rate,
                _fmt(_median(r.get("nrmse_test") for r in rr)), _fmt(_median(r.get("test_freq_hz") for r in rr))))
    return lines


def write_summary_md(path, rows, grid, stats):
    by_arm = {a: [r for r in rows if r["stance"] == a] for a in STANCES if any(r["stance"] == a for r in rows)}
    L = ["# HyQ campaign: PSE vs RSE", "",
         "Grid: stance %s, seeds %s, speeds %s m/s, delays [ticks] %s; %d trials, wall time %.1f s (%.2f trials/min)."
         % (",".join(grid["stances"]), _compact(grid["seeds"]), ",".join("%g" % v for v in grid["speeds"]),
            ",".join("controller default" if d is None else str(d) for d in grid["delays"]), len(rows),
            stats["wall_s"], stats["trials_per_min"]), "",
         "A trial *held the gait* when it completed (exit 0, summary.json written) and did not fall "
         "(trunk z < %g m or |roll|, |pitch| > %g rad). Crashed, timed-out and interrupted trials "
         "are listed but not counted as completed." % (firmware_params.FALL_MIN_HEIGHT_M,
                                                       firmware_params.FALL_MAX_TILT_RAD), "",
         "## Trials that held the gait, per arm", ""]
    L += _arm_table(by_arm)
    f = fisher(by_arm)
    L.append("")
    if f:
        L.append("Fisher exact test (two-sided), PSE vs RSE x held vs fell, completed trials: table %s, "
                 "odds ratio %s, **p = %.4g**." % (f["table"], _fmt(f["odds_ratio"]), f["p_value"]))
    else:
        L.append("Fisher exact test: needs both arms (pse and rse) with completed trials.")
    L += ["", "## Failures (fell or lost the gait) and bootstrap 95 % intervals over trials", ""]
    L += campaign_stats.arm_table(by_arm)
    if len(grid["speeds"]) > 1:
        L += ["", "## Per speed", ""] + _arm_table(by_arm, ("speed [m/s]", lambda r: r["speed"]))
    if len(grid["delays"]) > 1:
        L += ["", "## Per delay", ""] + _arm_table(by_arm, ("delay [ticks]", lambda r: r["delay_ticks"]))
    bad = [r for r in rows if r["status"] != "ok"]
    if bad:
        L += ["", "## Trials that did not complete", "", "| trial | status | detail |", "|---|---|---|"]
        L += ["| %s | %s | %s |" % (Path(r["dir"]).name, r["status"], (r.get("error") or "").replace("|", "/"))
              for r in bad]
    L += ["", "NRMSE: r_k = sqrt(mean over the 16 network outputs of (y_target - y_pred)^2) / R, R = max - min "
          "of all 16 targets during training; NRMSE test = sqrt(mean r_k^2) over the test phase.", ""]
    Path(path).write_text("\n".join(L))
    return f


def _compact(vals):
    """[1,2,3,5] -> '1-3,5'."""
    vals = sorted(vals)
    out, i = [], 0
    while i < len(vals):
        j = i
        while j + 1 < len(vals) and vals[j + 1] == vals[j] + 1:
            j += 1
        out.append(str(vals[i]) if i == j else "%d-%d" % (vals[i], vals[j]))
        i = j + 1
    return ",".join(out)


def write_results_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in CSV_FIELDS})


def plot_nrmse_all(path, rows, progress=True):
    """All trials' smoothed NRMSE from the closing start to the end (paper Fig. 6)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from hyqtools import hyq_log
    from hyqtools.hyq_progress import Progress
    fig, ax = plt.subplots(figsize=(10, 4.5))
    phases, dist, drawn = None, None, set()
    have = [r for r in rows if os.path.isfile(os.path.join(r["dir"], hyq_log.LOG_NAME))]
    t_lo = None
    with Progress(len(have), "plotting", enabled=progress and sys.stderr.isatty()) as bar:
        for r in have:
            bar.update(1)
            try:
                log = hyq_log.load_trial(r["dir"])
            except hyq_log.LogError:
                continue
            if log.n_ticks == 0 or not log.has_network:
                continue
            s = log.summary or {}
            phases = phases or s.get("phases")
            dist = dist or s.get("disturbance")
            closing = np.flatnonzero(log["phase"] >= 1)
            if len(closing) == 0:
                continue
            t0 = log.t[closing[0]]
            t_lo = t0 if t_lo is None else min(t_lo, t0)
            m = log.t >= t0
            arm = r["stance"]
            ax.plot(log.t[m], log["nrmse_avg"][m], ARM_STYLES[arm], color=ARM_COLORS[arm], lw=1,
                    label=arm.upper() if arm not in drawn else None)
            drawn.add(arm)
            if r.get("fell") and r.get("fall_time_s") is not None:
                k = min(int(np.searchsorted(log.t, r["fall_time_s"])), log.n_ticks - 1)
                ax.plot(log.t[k], log["nrmse_avg"][k], "kx", ms=8, mew=2,
                        label="fall detected" if "fall" not in drawn else None)
                drawn.add("fall")
    if phases:
        for name in ("closing", "test"):
            if phases.get(name):
                ax.axvline(phases[name][0], color="0.3", ls="--", lw=1)
                ax.text(phases[name][0], 1.0, " " + name, transform=ax.get_xaxis_transform(), va="top", fontsize=8)
    if dist and dist.get("start_s") is not None:
        ax.axvline(dist["start_s"], color="tab:purple", ls=":", lw=1.5, label="delay disturbance")
    if t_lo is not None:
        ax.set_xlim(left=t_lo)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("NRMSE (moving average, 1 gait period)")
    ax.set_title("Network prediction NRMSE, all trials (PSE green, RSE red)")
    if drawn:
        ax.legend(fontsize=8)
    fig.text(0.01, 0.005, "NRMSE: r_k = sqrt(mean over 16 outputs of (y_target - y_pred)^2) / R, R = max - min "
             "of all 16 targets during training; moving average over one gait period", fontsize=6.5, color="0.3")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_success_rate(path, rows):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for k, arm in enumerate(STANCES):
        rr = [r for r in rows if r["stance"] == arm]
        if not rr:
            continue
        groups = _group(rr, lambda r: r["delay_ticks"])
        xs = sorted(d for d in groups if d is not None)
        ys, lo, hi = [], [], []
        for d in xs:
            c = arm_counts(groups[d])
            p = c["held"] / c["completed"] if c["completed"] else float("nan")
            a, b = wilson(c["held"], c["completed"])
            ys.append(p)
            lo.append(p - a if c["completed"] else 0)
            hi.append(b - p if c["completed"] else 0)
        off = (k - 0.5) * 0.3   # side by side so the intervals do not hide each other
        ax.errorbar([x + off for x in xs], ys, yerr=[lo, hi], fmt="o-", color=ARM_COLORS[arm], capsize=3,
                    label="%s (n = %s per delay)" % (arm.upper(), "/".join(str(len(groups[d])) for d in xs)))
    ax.set_ylim(-0.05, 1.05)
    ax.set_xlabel("delay disturbance [ticks of %g ms]" % (1e3 * firmware_params.TICK_S))
    ax.set_ylabel("trials that held the gait")
    ax.set_title("Success rate vs delay (Wilson 95 % intervals)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


# ----------------------------------------------------------------- CLI
def build_parser():
    ap = argparse.ArgumentParser(prog="python -m hyqtools.campaign", description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="\n".join(__doc__.split("\n")[2:]))
    ap.add_argument("--stance", default="pse,rse", help="arms, comma separated: pse,rse (default both)")
    ap.add_argument("--seeds", help="seeds, e.g. 1-6 or 1,3,5-8 (default 1-6; 1-20 with --sweep)")
    ap.add_argument("--speeds", default="0", help="forward speeds [m/s], comma separated (default 0)")
    ap.add_argument("--delays", help="delay disturbance lengths [ticks], comma separated (default: the controller's)")
    ap.add_argument("--out", required=True, help="campaign dir (created)")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="parallel local trials (default: cores)")
    ap.add_argument("--ctrl", default=str(REPO_ROOT / "hyq_ctrl"), help="trial program (default ./hyq_ctrl)")
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds before a trial is killed (default 3600)")
    ap.add_argument("--executor", choices=("local", "dask"), default="local", help="where trials run")
    ap.add_argument("--scheduler", help="dask scheduler address tcp://HOST:PORT (with --executor=dask)")
    ap.add_argument("--sweep", action="store_true", help="robustness study: >= 20 seeds per arm, >= 2 delays")
    ap.add_argument("--plots", action="store_true", help="also draw nrmse.png (and success_rate.png)")
    ap.add_argument("--no-plots", action="store_true", help="no figures (the default; kept for old scripts)")
    ap.add_argument("--condition", default="", metavar="NAME",
                    help="label of this campaign's condition, recorded in results.csv (CTRL-OPTIONS after -- set it)")
    return ap


def split_ctrl_options(argv):
    """(own arguments, CTRL-OPTIONS after --) of a command line (sys.argv if None)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--" not in argv:
        return argv, []
    i = argv.index("--")
    return argv[:i], argv[i + 1:]


def parse_args(argv):
    argv, extra = split_ctrl_options(argv)
    ap = build_parser()
    args = ap.parse_args(argv)
    args.extra = extra
    try:
        args.stances = parse_stances(args.stance)
        seeds = args.seeds or (SWEEP_DEFAULT_SEEDS if args.sweep else "1-6")
        args.seed_list = parse_int_list(seeds, "--seeds")
        args.speed_list = parse_float_list(args.speeds, "--speeds")
        if any(v < 0 for v in args.speed_list):
            raise UsageError("--speeds must not be negative")
        delays = args.delays or (SWEEP_DEFAULT_DELAYS if args.sweep else None)
        args.delay_list = parse_int_list(delays, "--delays") if delays else [None]
        if args.jobs < 1:
            raise UsageError("--jobs must be at least 1")
        if args.timeout <= 0:
            raise UsageError("--timeout must be positive")
        if args.sweep and len(args.seed_list) < SWEEP_MIN_SEEDS:
            raise UsageError("--sweep needs at least %d seeds per arm (got %d)" % (SWEEP_MIN_SEEDS, len(args.seed_list)))
        if args.sweep and len(args.delay_list) < 2:
            raise UsageError("--sweep needs at least 2 delay values")
        if args.executor == "dask" and not args.scheduler:
            raise UsageError("--executor=dask needs --scheduler=tcp://HOST:PORT")
        if args.scheduler and args.executor != "dask":
            raise UsageError("--scheduler is only used with --executor=dask")
        ctrl = Path(args.ctrl)
        if not ctrl.is_file() or not os.access(str(ctrl), os.X_OK):
            raise UsageError("trial program %s is missing or not executable (build it: make sim)" % ctrl)
        args.ctrl = str(ctrl.resolve())
    except UsageError as e:
        ap.error(str(e))
    return args


def main(argv=None):
    args = parse_args(argv)
    from hyqtools.hyq_progress import Progress
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        sys.stderr.write("campaign: error: cannot create %s: %s\n" % (out, e))
        return 2
    specs = expand_grid(args.stances, args.seed_list, args.speed_list, args.delay_list, out, args.condition)
    jobs_list = [(s, trial_command(args.ctrl, s, args.extra)) for s in specs]
    started = time.time()
    t0 = time.monotonic()
    interrupted = False
    bar = Progress(len(specs), "trials")
    try:
        with bar:
            if args.executor == "dask":
                rows = run_dask(jobs_list, args.scheduler, args.timeout, bar)
            else:
                rows = run_local(jobs_list, args.jobs, args.timeout, bar)
    except UsageError as e:
        sys.stderr.write("campaign: error: %s\n" % e)
        return 2
    except KeyboardInterrupt:
        interrupted = True
        rows = [None] * len(specs)
    wall = time.monotonic() - t0
    for i, r in enumerate(rows):
        if r is None:   # never ran (interrupted): recorded, not dropped
            s = specs[i]
            rows[i] = {"condition": args.condition, "stance": s["stance"], "seed": s["seed"], "speed": s["speed"],
                       "delay_ticks": s["delay"], "status": "not_run", "dir": s["dir"], "error": "campaign interrupted"}
    counts = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    stats = {"wall_s": round(wall, 3), "trials": len(rows),
             "trials_per_min": round(len(rows) / wall * 60.0, 3) if wall > 0 else None}
    grid = {"stances": args.stances, "seeds": args.seed_list, "speeds": args.speed_list, "delays": args.delay_list,
            "condition": args.condition}
    write_results_csv(out / "results.csv", rows)
    f = write_summary_md(out / "summary.md", rows, grid, stats)
    if (args.plots or args.sweep) and not args.no_plots and not interrupted:
        if args.plots:
            plot_nrmse_all(out / "nrmse.png", rows)
        if len([d for d in args.delay_list if d is not None]) > 1:
            plot_success_rate(out / "success_rate.png", rows)
    camp = dict(stats, started_unix=started, executor=args.executor, jobs=args.jobs if args.executor == "local" else None,
                scheduler=args.scheduler, ctrl=args.ctrl, extra_args=args.extra, grid=grid, status_counts=counts,
                sweep=args.sweep, interrupted=interrupted, fisher=f,
                command_example=jobs_list[0][1] if jobs_list else None)
    (out / "campaign.json").write_text(json.dumps(camp, indent=1))
    sys.stderr.write("campaign: %d trials in %.1f s (%s) -> %s\n" % (
        len(rows), wall, ", ".join("%s %d" % kv for kv in sorted(counts.items())), out))
    return 130 if interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
