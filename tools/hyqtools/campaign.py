#!/usr/bin/env python3
"""Run a grid of HyQ trials (stance x seeds x speeds x delays) and tabulate them.

  python -m hyqtools.campaign --stance=pse,rse --seeds=1-6 [--speeds=0,0.25] [--delays=K,...]
              --out=DIR [--jobs=N] [--ctrl=PATH] [--timeout=S] [--plots]
              [--executor=local|dask --scheduler=tcp://HOST:PORT] [--sweep] [--condition=NAME] [--fork]
              [-- CTRL-OPTIONS]

Each trial runs
  CTRL --hal=ode --stance=S --seed=N --speed=V --delay-ticks=K \\
       --out=DIR/<stance>-s<seed>-v<speed>-d<delay> --no-plots --quiet [CTRL-OPTIONS]
(--delay-ticks is left out, and the dir ends in -ddef, when --delays is not given).
Outputs in DIR: results.csv (one row per trial, crashed and timed-out trials
included), summary.md (failures per arm and how each failed trial failed, Fisher
exact test, per-speed / per-delay breakdowns), campaign.json (wall time, throughput); with
--plots also nrmse.png (all trials, paper Fig. 6) and success_rate.png (when the
grid has several delays; --sweep draws it unasked).  Without them nothing but
the trials costs time: neither scipy nor matplotlib is imported.  --sweep is the
robustness study: >= 20 seeds per arm over >= 2 delays
(defaults --seeds=1-20 --delays=0,5,10,15,20,25 when those are not given).
With the dask executor the workers must see the same file system (CTRL and DIR).
--paired: the paired design (implies --fork): each arm and seed trains its network once and is
tested under every delay; summary.md compares each delay with the first over the same networks
(exact McNemar for failures, paired differences of NRMSE and frequency) beside the unpaired Fisher.
--fork: the trials of one arm, seed and speed that differ only in the delay run their common
prefix once, up to the disturbance's start, and continue from its checkpoint (hyqtools.campaigns.
forks; the same results, bit for bit).  A trial or prefix that ended well is not run again when
the campaign is run again over the same DIR with the same program (a killed campaign resumes).

Exit status: 0 campaign ran (whatever the trials did), 2 bad option, 130 interrupted.
"""
import argparse
import json
import os
import sys
import time
from pathlib import Path

from hyqtools.campaigns import forks, paired, plots, runner, summary
from hyqtools.campaigns.grid import (UsageError, expand_grid, parse_float_list, parse_int_list, parse_stances,
                                     split_ctrl_options, trial_command)
from hyqtools.lib import cli
from hyqtools.lib.outcome import CRITERIA, DEFAULT_CRITERION
from hyqtools.lib.paths import REPO_ROOT

SWEEP_MIN_SEEDS = 20
SWEEP_DEFAULT_SEEDS = "1-20"
SWEEP_DEFAULT_DELAYS = "0,5,10,15,20,25"


def build_parser():
    ap = cli.Parser(prog="python -m hyqtools.campaign", description=__doc__.split("\n")[0],
                    formatter_class=argparse.RawDescriptionHelpFormatter,
                    epilog="\n".join(__doc__.split("\n")[2:]))
    ap.add_argument("--stance", default="pse,rse", help="arms, comma separated: pse,rse (default both)")
    ap.add_argument("--seeds", help="seeds, e.g. 1-6 or 1,3,5-8 (default 1-6; 1-20 with --sweep)")
    ap.add_argument("--speeds", default="0", help="forward speeds [m/s], comma separated (default 0)")
    ap.add_argument("--delays", help="delay disturbance lengths [ticks], comma separated (default: the controller's)")
    ap.add_argument("--out", required=True, help="campaign dir (created)")
    ap.add_argument("--jobs", type=cli.count(1, 1024), default=os.cpu_count() or 1,
                    help="parallel local trials (default: cores)")
    ap.add_argument("--ctrl", default=str(REPO_ROOT / "hyq_ctrl"), help="trial program (default ./hyq_ctrl)")
    ap.add_argument("--timeout", type=cli.real(1e-3, 1e7), default=3600.0,
                    help="seconds before a trial is killed (default 3600)")
    ap.add_argument("--executor", choices=("local", "dask"), default="local", help="where trials run")
    ap.add_argument("--scheduler", help="dask scheduler address tcp://HOST:PORT (with --executor=dask)")
    ap.add_argument("--sweep", action="store_true", help="robustness study: >= 20 seeds per arm, >= 2 delays")
    ap.add_argument("--plots", action="store_true", help="also draw nrmse.png (and success_rate.png)")
    ap.add_argument("--no-plots", action="store_true", help="no figures (the default; kept for old scripts)")
    ap.add_argument("--criterion", choices=CRITERIA, default=DEFAULT_CRITERION,
                    help="how a trial fails (docs/experiment.md): prereg1 = fell or lost_gait; operator = "
                         "pre-registration 2's modes (default %s)" % DEFAULT_CRITERION)
    ap.add_argument("--fork", action="store_true",
                    help="run each shared prefix (arm, seed, speed; the delays differ) once and fork the trials")
    ap.add_argument("--paired", action="store_true",
                    help="paired design: --fork, and each delay compared with the first over the same networks "
                         "(McNemar, paired differences) in summary.md")
    ap.add_argument("--drop-logs", action="store_true",
                    help="the trials write no trial.lcmlog (hyq_ctrl --no-log): summaries only, the same "
                         "results (large sweeps)")
    ap.add_argument("--condition", default="", metavar="NAME",
                    help="label of this campaign's condition, recorded in results.csv (CTRL-OPTIONS after -- set it)")
    return ap


def _grid_args(args):
    """The grid's lists from the options (UsageError on a bad one)."""
    args.stances = parse_stances(args.stance)
    args.seed_list = parse_int_list(args.seeds or (SWEEP_DEFAULT_SEEDS if args.sweep else "1-6"), "--seeds")
    args.speed_list = parse_float_list(args.speeds, "--speeds")
    if any(v < 0 for v in args.speed_list):
        raise UsageError("--speeds must not be negative")
    delays = args.delays or (SWEEP_DEFAULT_DELAYS if args.sweep else None)
    args.delay_list = parse_int_list(delays, "--delays") if delays else [None]
    if args.sweep and len(args.seed_list) < SWEEP_MIN_SEEDS:
        raise UsageError("--sweep needs at least %d seeds per arm (got %d)" % (SWEEP_MIN_SEEDS, len(args.seed_list)))
    if args.sweep and len(args.delay_list) < 2:
        raise UsageError("--sweep needs at least 2 delay values")
    if args.paired and len([d for d in args.delay_list if d is not None]) < 2:
        raise UsageError("--paired needs at least 2 --delays (the levels each network is tested under)")
    args.fork = args.fork or args.paired


def _run_args(args):
    """How the trials run: jobs, time-out, executor, the trial program (UsageError on a bad one)."""
    if args.executor == "dask" and not args.scheduler:
        raise UsageError("--executor=dask needs --scheduler=tcp://HOST:PORT")
    if args.scheduler and args.executor != "dask":
        raise UsageError("--scheduler is only used with --executor=dask")
    ctrl = Path(args.ctrl)
    if not ctrl.is_file() or not os.access(str(ctrl), os.X_OK):
        raise UsageError("trial program %s is missing or not executable (build it: make sim)" % ctrl)
    args.ctrl = str(ctrl.resolve())


def parse_args(argv):
    argv, extra = split_ctrl_options(argv)
    ap = build_parser()
    args = ap.parse_args(argv)
    args.extra = extra
    try:
        _grid_args(args)
        _run_args(args)
    except UsageError as e:
        ap.error(str(e))
    return args


def execute(args, jobs_list, bar):
    if args.executor == "dask":
        return runner.run_dask(jobs_list, args.scheduler, args.timeout, bar)
    return runner.run_local(jobs_list, args.jobs, args.timeout, bar)


def run_forked(args, specs, out, stamp, bar):
    """The prefixes (with the trials that share none), then the forks; a fork whose prefix failed
    runs whole.  Every trial's row, in the order of specs."""
    prefixes, first, fork_jobs = forks.plan(specs, args.ctrl, args.extra, out, stamp)
    rows = execute(args, prefixes + first, bar)
    ok = [r["status"] == "ok" for r in rows[:len(prefixes)]]
    second = [(s, c) if ok[p] else (s, trial_command(args.ctrl, s, args.extra)) for s, c, p in fork_jobs]
    by_dir = {r["dir"]: r for r in rows[len(prefixes):] + execute(args, second, bar)}
    args.fork_stats = {"prefixes": len(prefixes), "prefixes_failed": ok.count(False), "forks": len(fork_jobs),
                       "fork_at_s": forks.fork_time(args.extra)}
    return [by_dir[s["dir"]] for s in specs]


def run(args, specs, jobs_list, out):
    """Every trial's row (those an interrupt left unrun recorded as not_run), and whether it was."""
    from hyqtools.lib.progress import Progress
    stamp = forks.program_sha(args.ctrl)
    n_prefixes = len(forks.plan(specs, args.ctrl, args.extra, out, stamp)[0]) if args.fork else 0
    bar = Progress(len(specs) + n_prefixes, "runs" if n_prefixes else "trials")
    try:
        with bar:
            if args.fork:
                return run_forked(args, specs, out, stamp, bar), False
            return execute(args, [(dict(s, stamp=stamp), c) for s, c in jobs_list], bar), False
    except KeyboardInterrupt:
        return [runner.not_run(s, args.condition) for s in specs], True


def write_outputs(out, args, rows, wall, started, interrupted, example):
    """results.csv, summary.md, the figures asked for and campaign.json."""
    counts = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    run_stats = {"wall_s": round(wall, 3), "trials": len(rows),
                 "trials_per_min": round(len(rows) / wall * 60.0, 3) if wall > 0 else None}
    grid = {"stances": args.stances, "seeds": args.seed_list, "speeds": args.speed_list, "delays": args.delay_list,
            "condition": args.condition, "criterion": args.criterion, "paired": args.paired}
    summary.write_results_csv(out / "results.csv", rows)
    f = summary.write_summary_md(out / "summary.md", rows, grid, run_stats)
    if (args.plots or args.sweep) and not args.no_plots and not interrupted:
        if args.plots:
            plots.plot_nrmse_all(out / "nrmse.png", rows)
        if len([d for d in args.delay_list if d is not None]) > 1:
            plots.plot_success_rate(out / "success_rate.png", rows)
    camp = dict(run_stats, started_unix=started, executor=args.executor,
                jobs=args.jobs if args.executor == "local" else None, scheduler=args.scheduler, ctrl=args.ctrl,
                extra_args=args.extra, grid=grid, status_counts=counts, sweep=args.sweep, interrupted=interrupted,
                fisher=f, command_example=example, forked=getattr(args, "fork_stats", None),
                paired=paired.compare(rows, args.delay_list) if args.paired and not interrupted else None)
    (out / "campaign.json").write_text(json.dumps(camp, indent=1))
    return counts


def main(argv=None):
    return cli.run("campaign", _main, argv)


def _main(argv=None):
    args = parse_args(argv)
    out = Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        sys.stderr.write("campaign: error: cannot create %s: %s\n" % (out, e))
        return 2
    specs = expand_grid(args.stances, args.seed_list, args.speed_list, args.delay_list, out, args.condition)
    for s in specs:
        s["criterion"] = args.criterion
        s["drop_log"] = args.drop_logs
    jobs_list = [(s, trial_command(args.ctrl, s, args.extra)) for s in specs]
    started, t0 = time.time(), time.monotonic()
    try:
        rows, interrupted = run(args, specs, jobs_list, out)
    except UsageError as e:
        sys.stderr.write("campaign: error: %s\n" % e)
        return 2
    wall = time.monotonic() - t0
    counts = write_outputs(out, args, rows, wall, started, interrupted, jobs_list[0][1] if jobs_list else None)
    sys.stderr.write("campaign: %d trials in %.1f s (%s) -> %s\n" % (
        len(rows), wall, ", ".join("%s %d" % kv for kv in sorted(counts.items())), out))
    return 130 if interrupted else 0


if __name__ == "__main__":
    sys.exit(main())
