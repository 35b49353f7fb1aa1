"""hyqtools.campaign --fork with the real trial program (issue 26 item 2): the trials that differ
only in the delay run their shared prefix once and fork from its checkpoint, with results identical
to running every trial whole; a campaign run again over its directory does not redo the trials and
prefixes that finished (a killed campaign resumes)."""
import csv
import json
import shutil
import subprocess
import sys
from pathlib import Path

import lcm
import pytest

REPO = Path(__file__).resolve().parents[2]
CTRL = REPO / "hyq_ctrl"
SHORT = ["--train=4", "--closing=2", "--test=4", "--delay-at=8", "--delay-for=1"]
GRID = ["--stance=pse,rse", "--seeds=1-2", "--delays=0,3,6", "--jobs=2"]
TIMING = {"wall_s", "realtime_factor", "cpu_s", "realtime_factor_cpu", "time_shares", "tick_time_mean_us",
          "tick_time_max_us", "deadline_overruns"}


def campaign(out, *args):
    if not CTRL.exists():
        pytest.fail("%s is missing: run `make sim` first" % CTRL)
    p = subprocess.run([sys.executable, "-m", "hyqtools.campaign", *GRID, "--out=%s" % out, *args, "--", *SHORT],
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    return out


def rows(out):
    """results.csv without what the wall clock and the directory decide."""
    with open(out / "results.csv") as f:
        return [{k: v for k, v in r.items() if k not in ("wall_s", "dir")} for r in csv.DictReader(f)]


def trial_record(d):
    events = [(e.eventnum, e.timestamp, e.channel, e.data) for e in lcm.EventLog(str(d / "trial.lcmlog"), "r")
              if e.channel != "HYQ_SUMMARY"]
    s = json.loads((d / "summary.json").read_text())
    return events, {k: v for k, v in s.items() if k not in TIMING}


def trial_dirs(out):
    return sorted(p for p in out.iterdir() if p.is_dir() and not p.name.startswith("_"))


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    d = tmp_path_factory.mktemp("camp")
    return campaign(d / "whole"), campaign(d / "fork", "--fork")


def test_forked_results_equal_whole_trials(both):
    whole, fork = both
    assert rows(fork) == rows(whole) and len(rows(whole)) == 12
    assert [p.name for p in trial_dirs(fork)] == [p.name for p in trial_dirs(whole)]
    for a, b in zip(trial_dirs(whole), trial_dirs(fork)):
        assert trial_record(a) == trial_record(b), a.name
    stats = json.loads((fork / "campaign.json").read_text())["forked"]
    assert stats == {"prefixes": 4, "prefixes_failed": 0, "forks": 12, "fork_at_s": 8.0}
    # the delays did change the trials (else forking proved nothing)
    assert len({r["nrmse_test"] for r in rows(whole) if r["stance"] == "rse" and r["seed"] == "1"}) == 3


def mtimes(out):
    return {p: p.stat().st_mtime_ns for p in out.rglob("*") if p.suffix in (".ckpt", ".json", ".lcmlog")
            and p.name not in ("campaign.json",)}


def test_a_campaign_run_again_redoes_only_what_is_missing(both, tmp_path):
    _, done = both
    out = campaign(tmp_path / "again", "--fork")
    before = mtimes(out)
    gone = out / "rse-s2-v0-d3"
    shutil.rmtree(gone)                                    # killed before this fork ran
    (out / "pse-s1-v0-d6" / "campaign_done.json").unlink()  # killed while this one ran
    campaign(out, "--fork")
    after = mtimes(out)
    redone = {p for p in after if before.get(p) != after[p]}
    assert {p.parent.name for p in redone} == {"rse-s2-v0-d3", "pse-s1-v0-d6"}
    assert not any(".ckpt" in p.name for p in redone)      # no prefix ran again
    assert rows(out) == rows(done)


def test_drop_logs_writes_no_logs_and_the_same_results(both, tmp_path):
    """--drop-logs: the trials and prefixes run with hyq_ctrl --no-log (no 26 MB log to write and
    no prefix to copy into each fork) and tabulate the very same rows."""
    _, fork = both
    out = campaign(tmp_path / "nolog", "--fork", "--drop-logs")
    assert rows(out) == rows(fork)
    assert not list(out.rglob("trial.lcmlog"))
    for a, b in zip(trial_dirs(fork), trial_dirs(out)):
        sa, sb = trial_record(a)[1], json.loads((b / "summary.json").read_text())
        assert {k: v for k, v in sb.items() if k not in TIMING} == dict(sa, log=None), a.name
