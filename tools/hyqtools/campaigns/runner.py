"""Running a campaign's trials: one trial program per grid point, on local threads or on dask
workers, each giving one results row (what its summary.json says, how it ended)."""
from concurrent.futures import ThreadPoolExecutor, as_completed
from pathlib import Path

from hyqtools.campaigns.grid import UsageError
from hyqtools.lib.outcome import outcome

# what a trial's summary.json gives a row: column -> (object, key)
SUMMARY_COLUMNS = {"fell": (None, "fell"), "fall_time_s": (None, "fall_time_s"), "nrmse_test": ("nrmse", "test"),
                   "test_freq_hz": ("gait", "test_freq_hz"), "lost_gait": ("gait", "lost_gait"),
                   "phase_slip_max_rad": ("gait", "phase_slip_max_rad"),
                   "phase_slip_final_rad": ("gait", "phase_slip_final_rad"),
                   "phase_slip_slope_rad_s": ("gait", "phase_slip_slope_rad_s"), "net_seed": ("world", "net_seed"),
                   "duty": ("gait", "duty"), "after_freq_hz": ("gait", "after_freq_hz"),
                   "after_swing_fraction": ("gait", "after_swing_fraction"),
                   "after_saturation_share": ("gait", "after_saturation_share"),
                   "after_clamp_share": ("gait", "after_clamp_share"),
                   "after_height_excursion_share": ("gait", "after_height_excursion_share"),
                   "after_front_hind_phase_rad": ("gait", "after_front_hind_phase_rad"),
                   "after_diagonal_phase_rad": ("gait", "after_diagonal_phase_rad"),
                   "friction_mu": ("world", "friction_mu"), "contact_stiffness_n_m": ("world", "contact_stiffness_n_m")}


# ----------------------------------------------------------------- one trial (runs on a worker)
DONE_FILE = "campaign_done.json"


def run_trial(spec, cmd, timeout):
    """Run one trial program; never raises for trial failures. Returns a results row.
    A run that ended well leaves DONE_FILE (its command, the program's SHA-256 spec["stamp"],
    its row): run again with the same, it is not redone (a killed campaign resumes).
    Self-contained (imports inside) so dask can ship it to a worker."""
    import json as _json
    import os as _os
    import signal as _signal
    import subprocess as _sp
    import time as _time
    done = _os.path.join(spec["dir"], DONE_FILE)
    stamp = {"cmd": list(cmd), "program_sha256": spec.get("stamp")}
    try:
        with open(done) as f:
            prev = _json.load(f)
        if prev.get("stamp") == stamp:
            return prev["row"]
    except (OSError, ValueError, AttributeError, KeyError):
        pass
    row = {"condition": spec.get("condition", ""), "stance": spec["stance"], "seed": spec["seed"],
           "speed": spec["speed"], "delay_ticks": spec["delay"], "status": "crashed", "returncode": None,
           "wall_s": None, "dir": spec["dir"], "error": "", "criterion": spec.get("criterion")}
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
        dist = summ.get("disturbance") or {}
        if row["delay_ticks"] is None:
            row["delay_ticks"] = dist.get("ticks")
        if row["returncode"] == 0:
            row["status"] = "interrupted" if summ.get("interrupted") else "ok"
    if row["status"] == "ok":
        with open(done + ".tmp", "w") as f:
            _json.dump({"stamp": stamp, "row": row}, f)
        _os.replace(done + ".tmp", done)
    return row


# ----------------------------------------------------------------- executors
def run_local(jobs_list, jobs, timeout, bar):
    results = [None] * len(jobs_list)
    with ThreadPoolExecutor(max_workers=jobs) as pool:
        futs = {pool.submit(run_trial, s, c, timeout): i for i, (s, c) in enumerate(jobs_list)}
        try:
            for f in as_completed(futs):
                i = futs[f]
                results[i] = score(f.result())
                bar.update(1, note=_note(results[i]))
        except KeyboardInterrupt:
            for f in futs:
                f.cancel()
            raise
    return results


# Trials per Dask task: about this many tasks per worker thread.  One task per trial costs the
# scheduler's round trip per trial (measured ~0.13 s on the 2-core machine under load, a fifth of
# a forked trial); a few tasks per worker keep the load balanced and amortise it.
DASK_TASKS_PER_THREAD = 8


def run_trials(jobs, timeout):
    """Several trials one after another (one Dask task)."""
    return [run_trial(s, c, timeout) for s, c in jobs]


def _crashed(spec, why):
    return {"condition": spec.get("condition", ""), "stance": spec["stance"], "seed": spec["seed"],
            "speed": spec["speed"], "delay_ticks": spec["delay"], "status": "crashed", "dir": spec["dir"],
            "criterion": spec.get("criterion"), "error": "dask: %s" % why}


def run_dask(jobs_list, scheduler, timeout, bar):
    from distributed import Client, as_completed as dask_completed
    try:
        client = Client(scheduler, timeout=15)
    except (OSError, TimeoutError) as e:
        raise UsageError("cannot reach dask scheduler %s: %s" % (scheduler, e))
    results = [None] * len(jobs_list)
    try:
        threads = max(1, sum(client.nthreads().values()))
        k = max(1, -(-len(jobs_list) // (DASK_TASKS_PER_THREAD * threads)))
        chunks = [list(range(i, min(i + k, len(jobs_list)))) for i in range(0, len(jobs_list), k)]
        futs = [client.submit(run_trials, [jobs_list[i] for i in ch], timeout, pure=False,
                              key="hyq-trials-%d-%s" % (ch[0], Path(jobs_list[ch[0]][0]["dir"]).name))
                for ch in chunks]
        index = {f.key: ch for f, ch in zip(futs, chunks)}
        for f in dask_completed(futs):
            try:
                rows = f.result()
            except Exception as e:  # a worker died or the task raised: record, never drop
                rows = [_crashed(jobs_list[i][0], e) for i in index[f.key]]
            for i, r in zip(index[f.key], rows):
                results[i] = score(r)
                bar.update(1, note=_note(results[i]))
    finally:
        client.close()
    return results


def _note(row):
    return "%s %s" % (Path(row["dir"]).name, row["status"])


def score(row):
    """The row's `failed` and `failure_mode` columns: the trial's outcome (hyqtools.lib.outcome)
    by the row's criterion; `failed` None when it gave none (crashed, timed out, interrupted)."""
    o = outcome(row)
    row["failed"] = o.failed if o.completed else None
    row["failure_mode"] = o.mode
    return row


def not_run(spec, condition):
    """The row of a trial that never ran (the campaign was interrupted): recorded, not dropped."""
    return {"condition": condition, "stance": spec["stance"], "seed": spec["seed"], "speed": spec["speed"],
            "delay_ticks": spec["delay"], "status": "not_run", "dir": spec["dir"], "error": "campaign interrupted",
            "criterion": spec.get("criterion"), "failure_mode": "not_run"}
