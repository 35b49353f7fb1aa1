"""hyq_ctrl's checkpoints end to end (issue 26 item 1, docs/checkpoints.md "The program"): a trial
resumed from a checkpoint equals the uninterrupted trial with the same options bit for bit
(every event of the log and every summary number but the wall-clock ones), for both arms, with
and without the realism factors, over --hal=ode and --hal=vbus; the options that would change the
prefix, and mismatched, truncated or foreign checkpoints, are refused with one line and exit 2."""
import hashlib
import json
import subprocess
from pathlib import Path

import lcm
import pytest

import can_attacker
from can_attacker import write_key
from hyqtools.lib.firmware_params import TICK_HZ
from test_net_stall_e2e import loop_like_trace, write_trace

REPO = Path(__file__).resolve().parents[2]
CTRL = REPO / "hyq_ctrl"
# a short trial: training, closing, testing, the delay disturbance from 8 s to 9 s
SHORT = ["--train=4", "--closing=2", "--test=4", "--delay-at=8", "--delay-for=1", "--seed=3"]
# what a summary reports of the wall clock (never the same twice)
TIMING = {"wall_s", "realtime_factor", "cpu_s", "realtime_factor_cpu", "time_shares", "tick_time_mean_us",
          "tick_time_max_us", "deadline_overruns"}
REALISM = ["--latency=4", "--latency-jitter=1", "--grf-source=torques", "--torque-noise=1", "--trunk-state=estimate"]
CKPT_OFF_BUILD_ID, CKPT_BUILD_ID_LEN, CKPT_HEADER_LEN, CKPT_OFF_LENGTH = 16, 80, 136, 128


def run(*args):
    if not CTRL.exists():
        pytest.fail("%s is missing: run `make sim` first" % CTRL)
    return subprocess.run([str(CTRL), *args], capture_output=True, text=True, timeout=600)


def trial(out, *args):
    p = run("--out=%s" % out, "--no-plots", "--quiet", *args)
    assert p.returncode == 0, p.stderr
    return out


def record(out):
    """Every log event (number, time, channel, bytes) but the summary's, and the summary without
    its wall-clock figures; the summary event is the summary.json it carries."""
    events = [(e.eventnum, e.timestamp, e.channel, e.data) for e in lcm.EventLog(str(out / "trial.lcmlog"), "r")
              if e.channel != "HYQ_SUMMARY"]
    s = json.loads((out / "summary.json").read_text())
    return events, {k: v for k, v in s.items() if k not in TIMING}


KEY = "@KEY@"      # a --bus-auth key file of the test's own
TRACE = "@TRACE@"  # a latency trace of the test's own
# hydraulic actuators are the default; a stall at 5 s and the trace act inside the prefix
CASES = {
    "pse-ode": ["--hal=ode"],
    "pse-ode-ideal": ["--hal=ode", "--actuator=ideal"],
    "rse-ode-realism": ["--hal=ode", "--stance=rse", *REALISM],
    "pse-ode-realism": ["--hal=ode", *REALISM],
    "rse-ode-ideal-realism": ["--hal=ode", "--stance=rse", "--actuator=ideal", *REALISM],
    "pse-ode-stall": ["--hal=ode", "--net-stall=5:200"],
    "rse-ode-trace": ["--hal=ode", "--stance=rse", "--latency-trace=" + TRACE],
    "rse-vbus": ["--hal=vbus", "--stance=rse"],
    "pse-vbus-ideal": ["--hal=vbus", "--actuator=ideal"],
    "pse-vbus-latency": ["--hal=vbus", "--latency=4", "--latency-jitter=1"],
    "rse-vbus-auth": ["--hal=vbus", "--stance=rse", "--bus-auth=" + KEY],
    "pse-vbus-auth-realism": ["--hal=vbus", "--bus-auth=" + KEY, "--latency=4", "--latency-jitter=1",
                              "--torque-noise=1"],
}


def own_files(tmp_path, args):
    """The cases' placeholders made files in tmp_path."""
    key = write_key(tmp_path / "bus.hex", "000102030405060708090a0b0c0d0e0f")
    lag, n_out = loop_like_trace(rows=3000, seed=2)
    trace = write_trace(tmp_path / "loop.trace", lag, n_out)
    return [a.replace(KEY, str(key)).replace(TRACE, str(trace)) for a in args]


@pytest.mark.parametrize("case", sorted(CASES))
def test_resumed_trial_equals_the_whole_one(tmp_path, case):
    opts = own_files(tmp_path, [*SHORT, *CASES[case]])
    whole = trial(tmp_path / "whole", *opts, "--delay-ticks=5")
    prefix = trial(tmp_path / "prefix", *opts, "--delay-ticks=0", "--checkpoint-at=3,7",
                   "--checkpoint-dir=%s" % (tmp_path / "ck"))
    assert sorted(p.name for p in (tmp_path / "ck").iterdir()) == ["t3.000.ckpt", "t7.000.ckpt"]
    # the disturbance acts from 8 s: a checkpoint at 7 s forks to another delay
    fork = trial(tmp_path / "fork", "--resume=%s" % (tmp_path / "ck/t7.000.ckpt"), "--delay-ticks=5")
    assert record(fork) == record(whole)
    # and one at 3 s (training) continues the very trial that wrote it
    again = trial(tmp_path / "again", "--resume=%s" % (tmp_path / "ck/t3.000.ckpt"))
    assert record(again) == record(prefix)
    assert record(prefix) != record(whole)   # the fork did change what it had to


def test_a_resumed_trial_checkpoints_again(tmp_path):
    trial(tmp_path / "a", *SHORT, "--checkpoint-at=2")
    b = trial(tmp_path / "b", "--resume=%s" % (tmp_path / "a/t2.000.ckpt"), "--checkpoint-at=2,6")
    assert not (b / "t2.000.ckpt").exists()   # behind it
    c = trial(tmp_path / "c", "--resume=%s" % (b / "t6.000.ckpt"))
    assert record(c) == record(tmp_path / "a")


@pytest.fixture(scope="module")
def checkpoint(tmp_path_factory):
    d = tmp_path_factory.mktemp("ck")
    trial(d / "src", *SHORT, "--duration=4", "--checkpoint-at=3")
    return d / "src/t3.000.ckpt"


def refused(tmp_path, *args):
    p = run("--out=%s" % (tmp_path / "x"), "--quiet", *args)
    assert p.returncode == 2, p.stderr
    assert len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert not (tmp_path / "x" / "summary.json").exists()
    return p.stderr


def reseal(buf):
    """The first section's SHA-256 trailer recomputed (so that only what was altered is seen)."""
    n = int.from_bytes(buf[CKPT_OFF_LENGTH:CKPT_OFF_LENGTH + 8], "little")
    buf[CKPT_HEADER_LEN + n:CKPT_HEADER_LEN + n + 32] = hashlib.sha256(bytes(buf[:CKPT_HEADER_LEN + n])).digest()
    return buf


@pytest.mark.parametrize("args, says", [
    (["--latency=3"], "--latency differs from the checkpoint's and acts from the start"),
    (["--stance=rse"], "--stance differs"),
    (["--hal=vbus"], "--hal differs"),
    (["--actuator=ideal"], "--actuator differs from the checkpoint's and acts from the start"),
    (["--delay-at=2"], "--delay-at differs from the checkpoint's and acts from 2.000 s, before the checkpoint's 3.000 s"),
    (["--delay-at=2.5", "--delay-ticks=4"], "acts from 2.500 s"),
])
def test_options_that_would_change_the_prefix_are_refused(tmp_path, checkpoint, args, says):
    assert says in refused(tmp_path, "--resume=%s" % checkpoint, *args)


def test_its_own_trial_directory_is_refused(tmp_path, checkpoint):
    p = run("--resume=%s" % checkpoint, "--out=%s" % checkpoint.parent, "--quiet")
    assert p.returncode == 2 and "its own --out" in p.stderr


def test_faults_are_refused(tmp_path):
    assert "--fault cannot be checkpointed" in refused(tmp_path, *SHORT, "--checkpoint-at=1",
                                                       "--fault=drop:0.1")


@pytest.mark.parametrize("alter, says", [
    (lambda b: b[:1000], "truncated"),
    (lambda b: b[:len(b) - 10], "truncated"),
    (lambda b: b + b"x", "after the end"),
    (lambda b: b"{\"not\": \"a checkpoint\"}" + b, "not a HyQ checkpoint"),
    (lambda b: reseal(b[:CKPT_OFF_BUILD_ID] + b"another build".ljust(CKPT_BUILD_ID_LEN, b"\0")
                      + b[CKPT_OFF_BUILD_ID + CKPT_BUILD_ID_LEN:]), "of build 'another build'"),
    (lambda b: b[:200] + bytes([b[200] ^ 1]) + b[201:], "damaged"),
])
def test_bad_checkpoints_are_refused(tmp_path, checkpoint, alter, says):
    bad = tmp_path / "bad.ckpt"
    bad.write_bytes(bytes(alter(bytearray(checkpoint.read_bytes()))))
    assert says in refused(tmp_path, "--resume=%s" % bad)


def test_a_missing_checkpoint_is_refused(tmp_path):
    assert "No such file" in refused(tmp_path, "--resume=%s" % (tmp_path / "none.ckpt"))


def test_a_prefix_stops_at_its_checkpoint_and_forks(tmp_path):
    """--checkpoint-stop: the trial ends at its checkpoint (what a campaign runs once per group)."""
    p = trial(tmp_path / "p", *SHORT, "--checkpoint-at=8", "--checkpoint-stop")
    assert json.loads((p / "summary.json").read_text())["ticks"] == 8 * TICK_HZ
    whole = trial(tmp_path / "whole", *SHORT, "--delay-ticks=7")
    fork = trial(tmp_path / "fork", "--resume=%s" % (p / "t8.000.ckpt"), "--delay-ticks=7")
    assert record(fork) == record(whole)


def test_a_stall_forks_where_the_link_is_on_anyway(tmp_path):
    """--net-stall acts from its first stall's start only where the link runs anyway (here a
    latency): a stall at 8 s forks from 7 s; without a latency it acts from the start (it turns
    the link on, which the tick records show from tick 0) and is refused."""
    lat = [*SHORT, "--latency=4"]
    whole = trial(tmp_path / "whole", *lat, "--net-stall=8:200")
    trial(tmp_path / "prefix", *lat, "--checkpoint-at=7")
    fork = trial(tmp_path / "fork", "--resume=%s" % (tmp_path / "prefix/t7.000.ckpt"), "--net-stall=8:200")
    assert record(fork) == record(whole)
    says = refused(tmp_path, "--resume=%s" % (tmp_path / "prefix/t7.000.ckpt"), "--net-stall=6:200")
    assert "--net-stall differs from the checkpoint's and acts from 6.000 s" in says
    trial(tmp_path / "plain", *SHORT, "--checkpoint-at=7")
    says = refused(tmp_path, "--resume=%s" % (tmp_path / "plain/t7.000.ckpt"), "--net-stall=8:200")
    assert "--net-stall differs from the checkpoint's and acts from 0.000 s" in says


def test_a_changed_latency_trace_is_refused(tmp_path):
    """The trace is read again on resume: rows other than the checkpoint's are refused."""
    lag, n_out = loop_like_trace(rows=3000, seed=2)
    trace = write_trace(tmp_path / "loop.trace", lag, n_out)
    trial(tmp_path / "a", *SHORT, "--latency-trace=%s" % trace, "--checkpoint-at=3")
    write_trace(trace, lag + 1, n_out)
    says = refused(tmp_path, "--resume=%s" % (tmp_path / "a/t3.000.ckpt"))
    assert "--latency-trace's rows differ" in says


def test_no_log_gives_the_same_summary_and_forks(tmp_path):
    """--no-log: no trial.lcmlog, the same summary (its "log" null); a checkpoint of such a trial
    forks with --no-log to the whole trial's summary, and is refused without it."""
    whole = trial(tmp_path / "whole", *SHORT, "--delay-ticks=5")
    p = trial(tmp_path / "p", *SHORT, "--no-log", "--checkpoint-at=7", "--checkpoint-stop")
    fork = trial(tmp_path / "fork", "--resume=%s" % (p / "t7.000.ckpt"), "--delay-ticks=5", "--no-log")
    assert not (p / "trial.lcmlog").exists() and not (fork / "trial.lcmlog").exists()
    assert json.loads((fork / "summary.json").read_text())["log"] is None
    s = json.loads((fork / "summary.json").read_text())
    assert dict({k: v for k, v in s.items() if k not in TIMING}, log="trial.lcmlog") == record(whole)[1]
    says = refused(tmp_path, "--resume=%s" % (p / "t7.000.ckpt"), "--no-plots")
    assert "its trial wrote no log (--no-log): resume it with --no-log" in says
    assert "add --no-plots" in refused(tmp_path, *SHORT, "--no-log")


def test_a_replay_attack_forks_with_the_bus_it_saw(tmp_path):
    """vbus inject=PATH under --bus-auth: an earlier trial's frames replayed after every SYNC (none
    accepted, each counted, the detectors trip): the attacker's place and every counter and
    detector are in the checkpoint, so the fork equals the whole attacked trial."""
    key = write_key(tmp_path / "bus.hex", "000102030405060708090a0b0c0d0e0f")
    log = tmp_path / "earlier.log"
    trial(tmp_path / "earlier", *SHORT, "--seed=7", "--bus-auth=%s" % key, "--hal=vbus:log=%s" % log)
    plan = [(f.tick, "after", f) for f in can_attacker.read_log(log) if f.tick >= 1]
    hal = "--hal=vbus:inject=%s" % can_attacker.write_inject(tmp_path / "attack.txt", plan)
    opts = [*SHORT, "--bus-auth=%s" % key, hal]
    whole = trial(tmp_path / "whole", *opts, "--delay-ticks=5")
    trial(tmp_path / "prefix", *opts, "--checkpoint-at=7", "--checkpoint-stop")
    fork = trial(tmp_path / "fork", "--resume=%s" % (tmp_path / "prefix/t7.000.ckpt"), "--delay-ticks=5")
    assert record(fork) == record(whole)
    rx = record(whole)[1]["hal_health"]["received"]
    assert rx["controller"]["bad_mac"] + rx["controller"]["spoofed"] > 0   # the attack did reach the bus
    can_attacker.write_inject(tmp_path / "attack.txt", plan[1:])
    says = refused(tmp_path, "--resume=%s" % (tmp_path / "prefix/t7.000.ckpt"))
    assert "inject=PATH's frames differ from those it was made with" in says
