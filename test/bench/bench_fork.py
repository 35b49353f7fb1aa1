"""The speed-up of campaign --fork on the delay dose-response of the pre-registered design
(tools/campaign_preregistered.sh: delay = 0, 10, 20, 40 ticks, both arms, its seeds), both ways in
one run on the local pool (2 jobs): every trial whole, then forked from each arm and seed's prefix.

  bench_fork.py OUT_DIR [SEEDS]      (default 1001-1020: 160 trials each way) -> JSON on stdout

Also what that gives the whole registered campaign (760 trials, of which only these 160 and the
baseline share prefixes: the other conditions change the trial from its start, and latency levels
feed the link's queue from the warm-up on), from the measured per-trial times.
"""
import csv
import json
import os
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

DELAYS = "0,10,20,40"
# per arm and seed, the registered campaign has 19 conditions; 5 of them share one prefix (the 4
# delay levels and the baseline, whose delay is the default 10 ticks)
REGISTERED_CONDITIONS, SHARING = 19, 5


def cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def campaign(out, seeds, *extra):
    shutil.rmtree(out, ignore_errors=True)
    load, c0, t0 = os.getloadavg()[0], cpu(), time.monotonic()
    subprocess.run([sys.executable, "-m", "hyqtools.campaign", "--stance=pse,rse", "--seeds=" + seeds,
                    "--delays=" + DELAYS, "--jobs=2", "--drop-logs", "--out=%s" % out, *extra], check=True,
                   stdout=subprocess.DEVNULL)
    wall, c = time.monotonic() - t0, cpu() - c0
    with open(out / "results.csv") as f:
        rows = [{k: v for k, v in r.items() if k not in ("wall_s", "dir")} for r in csv.DictReader(f)]
    return {"trials": len(rows), "wall_s": round(wall, 2), "cpu_s": round(c, 2), "loadavg_1min_before": load,
            "loadavg_1min_after": os.getloadavg()[0]}, rows


def main():
    out = Path(sys.argv[1])
    seeds = sys.argv[2] if len(sys.argv) > 2 else "1001-1020"
    out.mkdir(parents=True, exist_ok=True)
    whole, rw = campaign(out / "whole", seeds)
    fork, rf = campaign(out / "fork", seeds, "--fork")
    # a forked trial's cost relative to a whole one, and what it gives the registered campaign
    r = (fork["cpu_s"] / fork["trials"]) / (whole["cpu_s"] / whole["trials"])
    est = REGISTERED_CONDITIONS / ((REGISTERED_CONDITIONS - SHARING) + SHARING * r)
    print(json.dumps({
        "design": {"delays": DELAYS, "arms": ["pse", "rse"], "seeds": seeds},
        "whole": whole, "forked": fork,
        "results_identical": rw == rf,
        "forked_cost_per_trial_vs_whole_cpu": round(r, 3),
        "speedup_wall": round(whole["wall_s"] / fork["wall_s"], 3),
        "speedup_cpu": round(whole["cpu_s"] / fork["cpu_s"], 3),
        "registered_campaign_speedup_cpu_estimate": round(est, 3),
    }, indent=2))


if __name__ == "__main__":
    main()
