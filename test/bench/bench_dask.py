"""The campaign on Dask with a real scheduler and real workers: trials per minute
with 1 and with 2 worker processes, and the scaling between them.

  bench_dask.py OUT_DIR [SEEDS]     -> one JSON object on stdout

Starts `dask scheduler` and `dask worker` as separate processes (as a cluster
is run by hand), on 127.0.0.1 with a free port, one single-threaded worker
process per core asked for; runs hyqtools.campaign --executor=dask on them;
stops exactly the processes it started.
"""
import json
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

VENV_BIN = Path(sys.executable).parent
DASK = str(VENV_BIN / "dask")


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_workers(address, n, timeout=60.0):
    from distributed import Client
    with Client(address, timeout=timeout) as c:
        c.wait_for_workers(n, timeout=timeout)


def stop(procs):
    for p in procs:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGTERM)
    for p in procs:
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait()


def run(out, seeds, workers):
    port = free_port()
    address = "tcp://127.0.0.1:%d" % port
    log = open(out / ("dask-%dw.log" % workers), "w")
    procs = [subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--dashboard-address", ":0", "--no-show"], stdout=log, stderr=log,
                              start_new_session=True)]
    try:
        time.sleep(0.5)
        for _ in range(workers):
            procs.append(subprocess.Popen([DASK, "worker", address, "--nthreads", "1", "--nworkers", "1",
                                           "--no-dashboard", "--host", "127.0.0.1",
                                           "--local-directory", str(out / "dask-tmp")],
                                          stdout=log, stderr=log, start_new_session=True))
        wait_workers(address, workers)
        camp = out / ("campaign-%dw" % workers)
        subprocess.run([sys.executable, "-m", "hyqtools.campaign", "--executor=dask", "--scheduler=" + address,
                        "--stance=pse,rse", "--seeds=" + seeds, "--out=%s" % camp], check=True,
                       stdout=subprocess.DEVNULL)
        return json.loads((camp / "campaign.json").read_text())
    finally:
        stop(procs)
        log.close()


def main():
    out = Path(sys.argv[1])
    seeds = sys.argv[2] if len(sys.argv) > 2 else "1-4"
    out.mkdir(parents=True, exist_ok=True)
    one, two = run(out, seeds, 1), run(out, seeds, 2)
    print(json.dumps({
        "dask_trials": one["trials"],
        "dask_1_worker_trials_per_minute": one["trials_per_min"],
        "dask_2_workers_trials_per_minute": two["trials_per_min"],
        "dask_scaling_1_to_2_workers": round(two["trials_per_min"] / one["trials_per_min"], 3),
        "dask_setup": "dask scheduler + 1 or 2 `dask worker` processes (1 thread each) on 127.0.0.1; "
                      "campaign --stance=pse,rse --seeds=%s" % seeds,
    }, indent=2))


if __name__ == "__main__":
    main()
