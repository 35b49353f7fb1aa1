"""The bus on a real SocketCAN vcan (run by `make hil` inside the project's VM,
which sets VCAN_IN_VM=1; skipped elsewhere, the python-can way).  vcan1 is
used so the HIL trial's candump of vcan0 is not disturbed.

The VM runs under TCG on a shared host and may stall for seconds: every wait
here is a liveness limit of minutes, the lock-step deadline is the backend's
default (10 s), and a step waits for the event it needs (the trial running)
rather than for a fixed time.  Only tick counts and frame counts are asserted."""
import json
import os
import select
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

import can_attacker as A
from hyqtools.lib import firmware_params

pytestmark = pytest.mark.skipif(os.environ.get("VCAN_IN_VM") != "1",
                                reason="needs a real vcan: run `make hil` (sets VCAN_IN_VM=1)")

REPO = Path(__file__).resolve().parents[2]
CTRL, SIM = REPO / "hyq_ctrl", REPO / "hyq_sim"
IFACE = "vcan1"


LIVENESS = 600   # [s] for any process or wait: a hang ends, a slow VM passes (a loaded host slows it 5-10x)
_LIVE = []       # the processes a test started: none may outlive it and disturb the next one on vcan1


@pytest.fixture(autouse=True)
def _no_leftover_processes():
    yield
    while _LIVE:
        p = _LIVE.pop()
        if p.poll() is None:
            p.kill()
            p.wait(timeout=30)


def start_sim(tmp_path, *args):
    # --idle-timeout: a VM stall of seconds is not a lost controller
    p = subprocess.Popen([str(SIM), "--bus=can:%s" % IFACE, "--stats=%s" % (tmp_path / "sim.json"), "--quiet",
                          "--idle-timeout=120", *args], cwd=str(REPO), stderr=subprocess.PIPE, text=True)
    _LIVE.append(p)
    return p


def start_sim_listening(tmp_path, *args):
    """hyq_sim, once it listens on the bus (its socket bound: it says so on stderr), so that it
    receives every frame the controller sends.  Started together, the controller's first
    SESSION_CTRL frames (re-sent every 250 ms until answered) can go out before the simulator's
    socket exists: the 2 frames of 2525 that made this test an xfail, 5 of 2528 and 9 of 1272 in
    later runs (docs/threat_model.md, "Over vcan, measured")."""
    p = subprocess.Popen([str(SIM), "--bus=can:%s" % IFACE, "--stats=%s" % (tmp_path / "sim.json"),
                          "--idle-timeout=120", *args], cwd=str(REPO), stderr=subprocess.PIPE)
    _LIVE.append(p)
    said, end = b"", time.time() + LIVENESS
    while b"waiting for the controller" not in said and time.time() < end:
        if select.select([p.stderr], [], [], max(0.0, end - time.time()))[0]:
            chunk = os.read(p.stderr.fileno(), 4096)     # (no buffered reader: select sees all there is)
            if not chunk:
                break
            said += chunk
    assert b"waiting for the controller" in said, "hyq_sim did not come up: %r" % said
    return p


def wait_for_trial(trial_dir, proc_box, limit=LIVENESS):
    """Until the controller has logged ticks (the trial runs), at most limit s."""
    log = Path(trial_dir) / "trial.lcmlog"
    end = time.time() + limit
    while time.time() < end and "p" not in proc_box:
        if log.exists() and log.stat().st_size > 20000:
            return
        time.sleep(0.2)
    raise AssertionError("the trial did not start within %d s" % limit)


def ctrl(tmp_path, name, hal_args="", *args, timeout=LIVENESS, started=None):
    p = subprocess.Popen([str(CTRL), "--hal=can:%s,stats=%s%s" % (IFACE, tmp_path / (name + ".json"), hal_args),
                          "--mode=target", "--out=%s" % (tmp_path / name), "--no-plots", "--quiet", *args],
                         cwd=str(REPO), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _LIVE.append(p)
    if started is not None:
        started["proc"] = p
    out, err = p.communicate(timeout=timeout)
    return subprocess.CompletedProcess(p.args, p.returncode, out, err)


# A trial that frames are put into runs until they have surely reached both
# ends, not for a fixed time: under TCG the test's own sends and the lock-step
# trial go at speeds no one controls (a 4 s trial once ended before the last
# replayed frames reached the simulator).  It ends by SIGINT (a clean end:
# summary, statistics, SHUTDOWN to the nodes) and is compared with the vbus
# trial tick for tick over its length.
OPEN_ENDED = "--duration=600"


def end_trial_after_more_ticks(trial_dir, started, flushes=3):
    """SIGINT to the controller once its log has been written `flushes` more
    times from now: the trial has then gone on for ticks after this call, and
    each end reads its socket in order every tick, so every frame put on the
    bus before this call has been read (and counted) at both ends."""
    log = Path(trial_dir) / "trial.lcmlog"
    size, seen = log.stat().st_size, 0
    end = time.time() + LIVENESS
    while seen < flushes and time.time() < end and started["proc"].poll() is None:
        time.sleep(0.05)
        now = log.stat().st_size
        seen, size = seen + (now != size), now
    assert seen >= flushes, "the trial did not go on"
    started["proc"].send_signal(signal.SIGINT)


def assert_vbus_trial_prefix(tmp_path, trial_dir):
    """The interrupted trial over vcan1 is the vbus trial, tick for tick."""
    assert json.loads((Path(trial_dir) / "summary.json").read_text())["interrupted"] is True
    got = ticks(trial_dir)
    ref = vbus_ticks(tmp_path, (len(got) + 25) / firmware_params.TICK_HZ)
    assert got == ref[:len(got)]


def ticks(trial_dir):
    from hyqtools.lib import trial_log as hyq_log
    ev, _, _ = hyq_log.iter_events(str(Path(trial_dir) / "trial.lcmlog"))
    return [d for ch, d in ev if ch == "HYQ_TICK"]


def test_python_can_round_trip_on_vcan():
    import can
    with can.Bus(interface="socketcan", channel=IFACE) as a, can.Bus(interface="socketcan", channel=IFACE) as b:
        for i in range(50):
            a.send(can.Message(arbitration_id=0x100 + i, data=bytes([i] * 8), is_extended_id=False))
            m = b.recv(timeout=60.0)
            assert m is not None and m.arbitration_id == 0x100 + i and m.data == bytes([i] * 8)


def test_missing_interface_names_the_fix(tmp_path):
    p = subprocess.run([str(CTRL), "--hal=can:nosuch7", "--out=%s" % tmp_path, "--quiet", "--no-plots"],
                       capture_output=True, text=True, timeout=LIVENESS)
    assert p.returncode == 2 and "ip link add dev nosuch7 type vcan" in p.stderr


def test_no_simulator_times_out_with_sim_lost(tmp_path):
    p = ctrl(tmp_path, "c", ",connect=500", "--duration=1")
    assert p.returncode == 2 and "no answer" in p.stderr and "SIM_LOST" in p.stderr
    assert "within 500 ms" in p.stderr      # the connect limit it was given, not a default


def test_simulator_without_controller_stops(tmp_path):
    sim = start_sim(tmp_path, "--start-timeout=0.5")
    assert sim.wait(timeout=LIVENESS) == 3
    assert "controller lost" in sim.stderr.read()


def test_simulator_killed_mid_trial_is_reported(tmp_path):
    sim = start_sim(tmp_path)
    box = {}
    th = threading.Thread(target=lambda: box.update(p=ctrl(tmp_path, "c", "", "--duration=120")))
    th.start()
    wait_for_trial(tmp_path / "c", box)
    os.kill(sim.pid, signal.SIGKILL)
    sim.wait(timeout=LIVENESS)
    th.join(timeout=LIVENESS)
    p = box["p"]
    assert p.returncode == 1 and "simulator lost" in p.stderr and "SIM_LOST" in p.stderr
    s = json.loads((tmp_path / "c.json").read_text())
    # SIM_LOST after 25 silent ticks (hal/bus/bus.h BUS_LOST_TICKS), each counted as a time-out
    assert s["ticks_silent"] == 25 and s["timeouts"] >= 25 and 0 < s["ticks"] < 120 * int(firmware_params.TICK_HZ)


def test_simulator_side_faults_corrupt_and_kill_sim(tmp_path):
    """./hyq_sim --fault=corrupt:0.01 --fault=kill-sim:2: the controller rejects
    the corrupted frames and goes on without them; when the simulator dies at
    2 s the controller's watchdog says SENSOR_STALE on the 6th silent tick and
    the HAL SIM_LOST on the 25th; the trial's data are kept."""
    sim = start_sim(tmp_path, "--fault=corrupt:0.01", "--fault=kill-sim:2")
    p = ctrl(tmp_path, "c", "", "--duration=4")
    assert sim.wait(timeout=LIVENESS) == 4 and "kill-sim" in sim.stderr.read()
    assert p.returncode == 1 and "SIM_LOST" in p.stderr, p.stderr
    c = json.loads((tmp_path / "c.json").read_text())
    s = json.loads((tmp_path / "c" / "summary.json").read_text())
    assert c["bad_crc"] >= 1 and c["ticks_degraded"] >= 1
    assert s["faults"][0]["name"] == "SENSOR_STALE" and s["faults"][0]["tick"] <= 500 + 5
    assert [f["name"] for f in s["hal_health"]["faults"]] == ["SIM_LOST"]
    assert s["hal_health"]["faults"][0]["tick"] == 500 + 24


def test_injected_bad_frames_are_rejected_counted_and_ignored(tmp_path):
    """While a trial runs over vcan1, garbage is put on the bus: a valve
    command with a bad CRC, a replayed SYNC, a SYNC of the wrong length, an
    unknown id, an extended id, a sensor frame with a bad CRC.  Both ends
    reject and count each (the controller's ids at the controller, the nodes'
    at the simulator: spoofed); the trial is bit for bit the clean vbus trial."""
    import can
    sim = start_sim(tmp_path)
    box = {}
    th = threading.Thread(target=lambda: box.update(p=ctrl(tmp_path, "c", "", OPEN_ENDED, started=box)))
    with can.Bus(interface="socketcan", channel=IFACE) as bus:
        th.start()
        first = {}
        end = time.time() + LIVENESS
        while len(first) < 3 and time.time() < end:  # wait for the trial's own frames
            m = bus.recv(timeout=1.0)
            if m is not None and m.arbitration_id in (0x001, 0x022, 0x023):
                first[m.arbitration_id] = bytes(m.data)  # the latest: a replay is then stale, never "next"
        assert len(first) == 3, "the trial did not start"
        sync, cmd, pos = first[0x001], first[0x022], first[0x023]
        bad = [
            (0x022, bytes([cmd[0] ^ 0xFF]) + cmd[1:], False),   # VALVE_CMD_LF, bad CRC
            (0x001, sync, False),                               # replayed SYNC: stale (behind the clock)
            (0x001, sync[:4], False),                           # SYNC, wrong length
            (0x7FF, b"\x01\x02", False),                        # unknown id
            (0x022, cmd, True),                                 # extended id
            (0x023, bytes([pos[0] ^ 0x55]) + pos[1:], False),   # ENC_POS_LF to the controller, bad CRC
        ]
        for arb, data, ext in bad:
            bus.send(can.Message(arbitration_id=arb, data=data, is_extended_id=ext))
    end_trial_after_more_ticks(tmp_path / "c", box)
    th.join(timeout=LIVENESS)
    assert sim.wait(timeout=LIVENESS) == 0
    p = box["p"]
    assert p.returncode == 0, p.stderr
    s = json.loads((tmp_path / "sim.json").read_text())
    c = json.loads((tmp_path / "c.json").read_text())
    assert s["bad_crc"] >= 1 and s["bad_length"] >= 1 and s["stale"] >= 1
    assert s["unknown_id"] >= 2 and c["unknown_id"] >= 2 and c["bad_crc"] >= 1
    assert c["spoofed"] == 3 and s["spoofed"] == 1            # 3 frames with the controller's ids, 1 with a node's
    assert s["missed_commands"] == 0 and c["timeouts"] == 0
    # the summary shows both ends' counts by cause; the simulator's arrived over
    # the bus (heartbeats, the final report) and equal its own
    rx = json.loads((tmp_path / "c" / "summary.json").read_text())["hal_health"]["received"]
    assert rx["nodes"] == {k: s[k] for k in rx["nodes"]} and rx["controller"] == {k: c[k] for k in rx["controller"]}
    assert_vbus_trial_prefix(tmp_path, tmp_path / "c")


def test_realtime_mode_reports_rate_and_jitter(tmp_path):
    """--realtime paces the simulator at 250 Hz of the wall clock; the trial is
    unchanged (lock-step), the achieved rate and jitter are reported."""
    sim = start_sim(tmp_path, "--realtime")
    p = ctrl(tmp_path, "c", "", "--duration=2")
    assert p.returncode == 0, p.stderr
    assert sim.wait(timeout=LIVENESS) == 0
    s = json.loads((tmp_path / "sim.json").read_text())
    assert s["realtime"] is True and s["ticks"] == 499
    assert 0 < s["rate_hz"] <= 252.0          # never faster than the wall clock allows
    assert s["period_jitter_ms"] >= 0.0
    ref = subprocess.run([str(CTRL), "--hal=vbus", "--mode=target", "--duration=2", "--out=%s" % (tmp_path / "v"),
                          "--no-plots", "--quiet"], cwd=str(REPO), capture_output=True, text=True, timeout=LIVENESS)
    assert ref.returncode == 0 and ticks(tmp_path / "c") == ticks(tmp_path / "v")


def vbus_ticks(tmp_path, duration, *args):
    ref = subprocess.run([str(CTRL), "--hal=vbus", "--mode=target", "--duration=%s" % duration,
                          "--out=%s" % (tmp_path / "v"), "--no-plots", "--quiet", *args], cwd=str(REPO),
                         capture_output=True, text=True, timeout=LIVENESS)
    assert ref.returncode == 0, ref.stderr
    return ticks(tmp_path / "v")


def test_replayed_frames_with_cansend_are_rejected_and_a_sustained_replay_trips_frame_flood(tmp_path):
    """Frames recorded during a trial over vcan1 -- ENC_POS_LF (to the
    controller) and VALVE_CMD_LF (to the valves), 16 in a row each, every
    counter value -- replayed later with cansend one by one, then as a burst
    with canplayer: none accepted (the trial is bit for bit the vbus trial),
    each counted as stale or bad CRC at the end it was meant for and as
    spoofed at the end whose id it carries, and the burst trips FRAME_FLOOD
    at both ends."""
    import can
    sim = start_sim(tmp_path)
    box = {}
    th = threading.Thread(target=lambda: box.update(p=ctrl(tmp_path, "c", "", OPEN_ENDED, started=box)))
    rec = {0x023: [], 0x022: []}
    with can.Bus(interface="socketcan", channel=IFACE) as bus:
        th.start()
        end = time.time() + LIVENESS
        while min(len(v) for v in rec.values()) < 16 and time.time() < end:
            m = bus.recv(timeout=1.0)
            if m is not None and m.arbitration_id in rec and len(rec[m.arbitration_id]) < 16:
                rec[m.arbitration_id].append(bytes(m.data))
    assert all(sorted(d[1] & 15 for d in v) == list(range(16)) for v in rec.values()), rec
    for arb, frames in rec.items():                       # one by one, with cansend
        for d in frames:
            subprocess.run(["cansend", IFACE, "%03X#%s" % (arb, d.hex().upper())], check=True, timeout=30)
    burst = tmp_path / "burst.log"                        # sustained: 20 rounds of all 32, back to back
    burst.write_text("".join("(0.000000) %s %03X#%s\n" % (IFACE, arb, d.hex().upper())
                             for _ in range(20) for arb, frames in rec.items() for d in frames))
    subprocess.run(["canplayer", "-I", str(burst), "-t", "-g", "0"], check=True, timeout=LIVENESS)
    end_trial_after_more_ticks(tmp_path / "c", box)
    th.join(timeout=LIVENESS)
    assert sim.wait(timeout=LIVENESS) == 0
    p = box["p"]
    assert p.returncode == 0, p.stderr
    n = 21 * 16                                           # replayed frames of each message
    c = json.loads((tmp_path / "c.json").read_text())
    s = json.loads((tmp_path / "sim.json").read_text())
    # a frame the kernel dropped from a full receive queue never reached the
    # check: say so first (the socket asks for a 1 MiB queue, SO_RCVBUFFORCE)
    assert c["rx_overflow"] == 0 and s["rx_overflow"] == 0, (json.dumps(c), json.dumps(s))
    assert c["stale"] + c["bad_crc"] == n and c["spoofed"] == n and c["rejected"] == 2 * n, json.dumps(c)
    assert s["stale"] + s["bad_crc"] == n and s["spoofed"] == n and s["rejected"] == 2 * n, json.dumps(s)
    assert c["frame_flood"] and s["frame_flood"]
    h = json.loads((tmp_path / "c" / "summary.json").read_text())["hal_health"]
    assert "FRAME_FLOOD" in {f["name"] for f in h["faults"]}
    assert_vbus_trial_prefix(tmp_path, tmp_path / "c")


def live_inspect(tmp_path, name, *args):
    """can_inspect --iface IFACE recording until stopped (SIGINT), analysed then."""
    cap = tmp_path / (name + ".log")
    p = subprocess.Popen([str(REPO / ".venv" / "bin" / "python"), "-m", "hyqtools.can_inspect", "--iface", IFACE,
                          "--seconds", "600", "--capture", str(cap), "--json", str(tmp_path / (name + ".json")),
                          *args], cwd=str(REPO), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _LIVE.append(p)
    end = time.time() + LIVENESS
    while not cap.exists() and time.time() < end:         # candump is up (python starts slowly in the VM)
        time.sleep(0.2)
    time.sleep(1.0)
    return p


def live_report(tmp_path, name, p):
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)                          # ends the recording: then the analysis
    out, err = p.communicate(timeout=LIVENESS)
    report = tmp_path / (name + ".json")
    # without its report, what the inspector said is the only clue: show it
    assert report.exists(), "can_inspect exited %s without %s\nstdout:\n%s\nstderr:\n%s" % (
        p.returncode, report.name, out[-3000:], err[-3000:])
    return json.loads(report.read_text()), out, err


def test_authenticated_trial_over_vcan_is_the_vbus_trial_and_live_inspection_keeps_up(tmp_path):
    """--bus-auth on both processes: every frame on vcan1 is CAN FD with
    bit-rate switch (vcan1 has mtu 72), none rejected, the trial bit for bit
    the vbus trial.  can_inspect --iface records the whole 250 Hz trial live:
    it sees every frame both processes sent (or says how many the kernel
    dropped) and checks every MAC."""
    key = A.write_key(tmp_path / "bus.hex", "0f1e2d3c4b5a69788796a5b4c3d2e1f0")
    live = live_inspect(tmp_path, "cap", "--bus-auth", str(key))
    sim = start_sim(tmp_path, "--bus-auth=%s" % key)
    p = ctrl(tmp_path, "c", "", "--duration=1", "--bus-auth=%s" % key)
    assert p.returncode == 0, p.stderr
    assert sim.wait(timeout=LIVENESS) == 0
    rep, out, err = live_report(tmp_path, "cap", live)
    c = json.loads((tmp_path / "c.json").read_text())
    s = json.loads((tmp_path / "sim.json").read_text())
    assert c["rejected"] == 0 and s["rejected"] == 0 and c["timeouts"] == 0
    assert ticks(tmp_path / "c") == vbus_ticks(tmp_path, 1)
    # The capture holds the session handshake: can_inspect derives the session key from its nonces
    # and checks every frame's MAC with it, the handshake's own under the bus key.
    assert rep["mode"] == "secured" and rep["mac_checked"] and rep["errors"] == 0, out
    assert len(rep["sessions"]) == 1 and rep["sessions"][0]["errors"] == 0, out
    assert rep["capture_dropped"] is not None, err
    assert rep["format"].get("fd_brs", 0) == rep["frames"] == c["tx_frames"] + s["tx_frames"] - rep["capture_dropped"]
    assert rep["capture_kept_up"] or "dropped" in out


def test_wrong_key_or_one_sided_auth_over_vcan_fails_at_start_up(tmp_path):
    key = A.write_key(tmp_path / "a.hex", "0f1e2d3c4b5a69788796a5b4c3d2e1f0")
    other = A.write_key(tmp_path / "b.hex", "00112233445566778899aabbccddeeff")
    for sim_args, ctrl_args, sim_needle, ctrl_needle in (
            (["--bus-auth=%s" % key], ["--bus-auth=%s" % other], "different --bus-auth keys", "different --bus-auth keys"),
            ([], ["--bus-auth=%s" % key], "start hyq_sim with the same --bus-auth", "do not authenticate"),
            (["--bus-auth=%s" % key], [], "give hyq_ctrl the same --bus-auth", "give hyq_ctrl the same --bus-auth")):
        sim = start_sim(tmp_path, *sim_args)
        p = ctrl(tmp_path, "c", "", "--duration=1", *ctrl_args)
        assert sim.wait(timeout=LIVENESS) == 2
        sim_lines = sim.stderr.read().strip().splitlines()
        assert len(sim_lines) == 1 and sim_needle in sim_lines[0], sim_lines
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and ctrl_needle in lines[0], p.stderr


def test_a_replay_across_sessions_over_vcan_is_never_accepted(tmp_path):
    """Issue 23's attack, repeated: frames recorded in an earlier trial with
    the same key (another seed, here over vbus in this VM), every one sent
    by an attacker node (python-can) right after each SYNC of the same tick
    number of an authenticated trial over vcan1.  None accepted: each end
    accepts exactly the frames the other sent; every attacker frame is
    rejected (a bad MAC, or spoofed at the end whose id it carries); no tick
    degraded; the trial bit for bit the clean authenticated vbus trial."""
    import can
    key = A.write_key(tmp_path / "bus.hex", "1f2e3d4c5b6a79889786a5b4c3d2e1f0")
    rec = tmp_path / "earlier.log"
    p = subprocess.run([str(CTRL), "--hal=vbus:log=%s" % rec, "--bus-auth=%s" % key, "--mode=target", "--duration=2",
                        "--seed=7", "--out=%s" % (tmp_path / "earlier"), "--no-plots", "--quiet"], cwd=str(REPO),
                       capture_output=True, text=True, timeout=LIVENESS)
    assert p.returncode == 0, p.stderr
    frames = A.by_tick(f for f in A.read_log(rec) if f.tick >= 1)
    sent = []
    stop = threading.Event()

    def attacker():
        with can.Bus(interface="socketcan", channel=IFACE, fd=True) as bus:
            while not stop.is_set():
                m = bus.recv(timeout=0.5)
                if m is None or m.arbitration_id != 0x001 or len(m.data) < 5:
                    continue
                tick = m.data[2] | m.data[3] << 8 | m.data[4] << 16     # SYNC's Tick (bits 16-39)
                for f in frames.get(tick, []):
                    A.send_socketcan(bus, f)
                    sent.append(f)

    sim = start_sim_listening(tmp_path, "--bus-auth=%s" % key, "--seed=2")
    th = threading.Thread(target=attacker, daemon=True)
    th.start()
    c_run = ctrl(tmp_path, "c", "", "--duration=2", "--seed=2", "--bus-auth=%s" % key)
    stop.set()
    th.join(timeout=LIVENESS)
    assert c_run.returncode == 0, c_run.stderr
    assert sim.wait(timeout=LIVENESS) == 0
    c = json.loads((tmp_path / "c.json").read_text())
    s = json.loads((tmp_path / "sim.json").read_text())
    assert c["rx_overflow"] == 0 and s["rx_overflow"] == 0, (json.dumps(c), json.dumps(s))
    assert len(sent) > 1000, len(sent)
    # accepted: exactly the other end's frames (the nodes' last answers to SHUTDOWN may come after the
    # controller's last read); everything else each end received was rejected
    assert c["tx_full"] == 0 and s["tx_full"] == 0
    assert s["accepted"] == c["tx_frames"], (json.dumps(c), json.dumps(s))
    assert 0 <= s["tx_frames"] - c["accepted"] <= 6                      # one per node, as hil_check allows
    assert c["rejected"] == c["rx_frames"] - c["accepted"] > 0 and s["rejected"] == s["rx_frames"] - s["accepted"] > 0
    # every rejection has its reason (hyq_can_rejected's sum): a replayed frame fails its MAC, or is
    # refused before the MAC check (its CRC over another tick, a repeat, a stale frame)
    reasons = ("unknown_id", "bad_length", "bad_crc", "stale", "repeated", "wrong_sequence", "counter_errors",
               "bad_mac", "spoofed", "implausible")
    for end in (c, s):
        assert sum(end[k] for k in reasons) == end["rejected"], {k: end[k] for k in reasons}
    assert c["ticks_degraded"] == 0 and c["timeouts"] == 0
    assert ticks(tmp_path / "c") == vbus_ticks(tmp_path, 2, "--seed=2", "--bus-auth=%s" % key)
    h = json.loads((tmp_path / "c" / "summary.json").read_text())["hal_health"]
    assert h["bus_authenticated"] is True and "FRAME_SPOOFED" in {f["name"] for f in h["faults"]}
    print("cross-session replay over vcan: %d frames sent, 0 accepted; controller rejected %d (bad MAC %d, spoofed %d), "
          "simulator %d" % (len(sent), c["rejected"], c["bad_mac"], c["spoofed"], s["rejected"]))
