"""Throughput of a dose-response sweep forked from shared prefixes (issue 26 item 4): one factor
(the delay disturbance's length) at many levels, both arms, several seeds; each arm and seed runs
its first 159 s once and forks every level from that checkpoint (hyqtools.campaign --fork).

  bench_sweep.py OUT_DIR [SEEDS] [DELAYS]     (default 1-10 and 0-49: 2 x 10 x 50 = 1,000 trials)
                                              -> one JSON object on stdout

Runs the sweep three times: on the local pool (2 jobs), on Dask (distributed.LocalCluster: a real
scheduler and 2 single-threaded worker processes), on the local pool again; Dask is held against
the mean of the two local runs (the machine's load drifts between runs).  Every trial is a full 180 s trial (its log
and summary those of the trial run whole); the rate counts them so: trials / wall hour.  No logs are
written (--drop-logs: hyq_ctrl --no-log; 26 MB each otherwise).  The figures depend on the machine's load, printed
beside them (loadavg before and after each run).
"""
import json
import os
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

GOAL_TRIALS_PER_HOUR = 10000
DASK_WITHIN = 0.10


def children_cpu_s():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def self_cpu_s():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def campaign(out, seeds, delays, executor_args):
    shutil.rmtree(out, ignore_errors=True)
    load0, cpu0, t0 = os.getloadavg()[0], children_cpu_s(), time.monotonic()
    subprocess.run([sys.executable, "-m", "hyqtools.campaign", "--fork", "--drop-logs", "--stance=pse,rse",
                    "--seeds=" + seeds, "--delays=" + delays, "--out=%s" % out, *executor_args], check=True,
                   stdout=subprocess.DEVNULL)
    wall = time.monotonic() - t0
    camp = json.loads((out / "campaign.json").read_text())
    assert camp["status_counts"].get("ok") == camp["trials"], camp["status_counts"]
    return {"trials": camp["trials"], "prefixes": camp["forked"]["prefixes"], "wall_s": round(wall, 2),
            "trials_per_hour": round(camp["trials"] / wall * 3600.0),
            "cpu_s_local_processes": round(children_cpu_s() - cpu0, 2),
            "loadavg_1min_before": load0, "loadavg_1min_after": os.getloadavg()[0]}


def on_dask(out, seeds, delays):
    """The workers are this process's children: once the cluster has shut down, their CPU time (and
    their trials') is counted; the scheduler runs in this process (its CPU time: RUSAGE_SELF)."""
    import dask
    from distributed import LocalCluster
    cpu0, self0 = children_cpu_s(), self_cpu_s()
    # The workers' statistical profiler samples every thread each 10 ms (0.035 CPU-s per second
    # measured on an idle cluster here): a diagnostic a throughput run does not read.
    with dask.config.set({"distributed.worker.profile.enabled": False}), LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                      host="127.0.0.1", local_directory=str(out.parent / "dask-tmp")) as cluster:
        r = campaign(out, seeds, delays, ["--executor=dask", "--scheduler=" + cluster.scheduler_address])
    r.pop("cpu_s_local_processes")
    r["cpu_s_cluster_and_trials"] = round(children_cpu_s() - cpu0 + self_cpu_s() - self0, 2)
    return r


def main():
    out = Path(sys.argv[1])
    seeds = sys.argv[2] if len(sys.argv) > 2 else "1-10"
    delays = sys.argv[3] if len(sys.argv) > 3 else "0-49"
    out.mkdir(parents=True, exist_ok=True)
    local1 = campaign(out / "local", seeds, delays, ["--jobs=2"])
    dask = on_dask(out / "dask", seeds, delays)
    local2 = campaign(out / "local", seeds, delays, ["--jobs=2"])
    local = {"trials": local1["trials"], "prefixes": local1["prefixes"], "runs": [local1, local2],
             "trials_per_hour": round((local1["trials_per_hour"] + local2["trials_per_hour"]) / 2),
             "cpu_s_local_processes": round((local1["cpu_s_local_processes"] + local2["cpu_s_local_processes"]) / 2, 2)}
    # CPU per trial on the local pool: what an otherwise idle 2-core machine would reach
    idle_rate = local["trials"] / (local["cpu_s_local_processes"] / 2.0) * 3600.0
    print(json.dumps({
        "sweep": {"factor": "delay_ticks", "levels": delays, "seeds": seeds, "arms": ["pse", "rse"],
                  "trial_s": 180, "forked_from_s": 159},
        "local_pool": local,
        "dask_local_cluster_2_workers": dask,
        "trials_per_hour_local": local["trials_per_hour"],
        "trials_per_hour_dask": dask["trials_per_hour"],
        "dask_vs_local": round(dask["trials_per_hour"] / local["trials_per_hour"], 3),
        "dask_vs_local_cpu": round(local["cpu_s_local_processes"] / dask["cpu_s_cluster_and_trials"], 3),
        "trials_per_hour_2_idle_cores_from_cpu": round(idle_rate),
        "goal_trials_per_hour": GOAL_TRIALS_PER_HOUR,
        "goal_met_local": local["trials_per_hour"] >= GOAL_TRIALS_PER_HOUR,
        "dask_within_10_percent": abs(dask["trials_per_hour"] / local["trials_per_hour"] - 1.0) <= DASK_WITHIN,
        # the same by CPU time, which the machine's load moves far less than wall time
        "dask_within_10_percent_cpu": abs(local["cpu_s_local_processes"] / dask["cpu_s_cluster_and_trials"] - 1.0)
        <= DASK_WITHIN,
    }, indent=2))
    shutil.rmtree(out / "dask-tmp", ignore_errors=True)


if __name__ == "__main__":
    main()
