"""hyqtools.hil_check tells candump's capture loss from bus errors.

A HIL run directory is made on the host without a vcan: the vbus trial is
the "vcan" trial (the two are bit for bit the same by design) and its frame
log is the "candump" log; the two processes' statistics are the counts of
what each sender put on that log.  Then frames are taken out of the capture
only (the nodes still saw them: capture loss, a pass), or out of what the
nodes received too (a bus error, a failure), or one frame is corrupted."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CTRL = REPO / "hyq_ctrl"
CHECK = [sys.executable, "-m", "hyqtools.hil_check"]
CTRL_IDS = {0x001, 0x002, 0x003, 0x022, 0x042, 0x062, 0x082}   # SYNC ARM HEARTBEAT_CTRL VALVE_CMD_*
N_NODES = 6


def frame_id(line):
    """The CAN id of a candump log line: "(t) iface ID#DATA"."""
    return int(line.split()[2].split("#")[0], 16)


@pytest.fixture(scope="module")
def base_run(tmp_path_factory):
    if not CTRL.exists():
        pytest.fail("hyq_ctrl is missing: run `make sim` first")
    run = tmp_path_factory.mktemp("hilrun")
    args = ["--mode=target", "--duration=8", "--no-plots", "--quiet"]
    for hal, name in (("vbus:log=%s" % (run / "vbus.log"), "vbus"), ("ode", "ode")):
        subprocess.run([str(CTRL), "--hal=" + hal, *args, "--out=%s" % (run / name)], check=True, timeout=300,
                       capture_output=True)
    shutil.copytree(run / "vbus", run / "ctrl")
    lines = (run / "vbus.log").read_text().splitlines(True)
    ctrl_n = sum(1 for l in lines if frame_id(l) in CTRL_IDS)
    node_n = len(lines) - ctrl_n
    (run / "candump.log").write_text("".join(lines))
    zero = dict(rejected=0, lost=0, rx_overflow=0, unknown_id=0, bad_crc=0)
    cs = dict(zero, tx_frames=ctrl_n, rx_frames=node_n - N_NODES, accepted=node_n - N_NODES, timeouts=0,
              ticks_degraded=0, rtt_mean_us=0.0)
    ss = dict(zero, tx_frames=node_n, rx_frames=ctrl_n, accepted=ctrl_n, missed_commands=0, exit=0)
    (run / "ctrl_stats.json").write_text(json.dumps(cs))
    (run / "sim_stats.json").write_text(json.dumps(ss))
    return run


def variant(base, tmp_path, drop=None, corrupt_line=None, node_view=None, edit=None):
    run = tmp_path / "run"
    shutil.copytree(base, run)
    lines = (run / "candump.log").read_text().splitlines(True)
    if edit:
        lines = edit(lines)
    if drop:
        a, b = drop
        lines = lines[:a] + ["DROPCOUNT: dropped %d CAN frames on 'vcan0' socket (total drops %d)\n" % (b - a, b - a)] \
            + lines[b:]
    if corrupt_line is not None:
        head, data = lines[corrupt_line].rstrip("\n").split("#")
        lines[corrupt_line] = "%s#%02X%s\n" % (head, int(data[:2], 16) ^ 0x5A, data[2:])
    (run / "candump.log").write_text("".join(lines))
    if node_view:
        node_view(run)
    p = subprocess.run(CHECK + [str(run), "--json", str(run / "hil.json")], capture_output=True, text=True,
                       timeout=300)
    return p, json.loads((run / "hil.json").read_text()) if (run / "hil.json").exists() else None


def test_clean_capture_passes(base_run, tmp_path):
    p, r = variant(base_run, tmp_path)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "HIL PASSED" in p.stdout and r["capture"]["capture_lost"] == 0


def test_node_frames_recorded_before_the_sync_they_answer_pass(base_run, tmp_path):
    """On the VM's two-CPU vcan, candump once recorded the simulator's first three
    answers to the first SYNC before that SYNC itself (the fan-out of one frame to
    the sockets raced the other process's reply): the order per sender is what the
    check compares, and it is intact."""
    def overtake(lines):
        sync = next(i for i, l in enumerate(lines) if frame_id(l) == 0x001)
        answers = [i for i in range(sync + 1, len(lines)) if frame_id(lines[i]) not in CTRL_IDS][:3]
        moved = [lines[i] for i in answers]
        rest = [l for i, l in enumerate(lines) if i not in answers]
        return rest[:sync] + moved + rest[sync:]
    p, r = variant(base_run, tmp_path, edit=overtake)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "vcan frames == vbus frames   ok" in p.stdout


def test_capture_loss_is_not_a_bus_error(base_run, tmp_path):
    """candump missed 300 frames in a burst (its socket overflowed while the VM
    stalled); both nodes received every frame: the run passes, and says why."""
    p, r = variant(base_run, tmp_path, drop=(3000, 3300))
    assert p.returncode == 0, p.stdout + p.stderr
    assert "capture loss" in p.stdout and "not bus errors" in p.stdout
    assert r["capture"]["capture_lost"] == 300 and r["capture"]["candump_dropcount"] == 300
    assert r["candump"]["errors_sequence"] > 0 and r["candump"]["errors_corrupt"] == 0
    # the frames between the gap and the next SYNC: their tick named by that SYNC, not corrupt
    assert r["candump"]["after_capture_gap"] > 0


def test_frames_the_controller_missed_too_are_bus_errors(base_run, tmp_path):
    """The same frames missing, but the controller's own counters say it did not
    receive them either (its counter checks saw the gaps): a bus error."""
    def lossy(run):
        cs = json.loads((run / "ctrl_stats.json").read_text())
        cs.update(rx_frames=cs["rx_frames"] - 210, lost=210, ticks_degraded=17)
        (run / "ctrl_stats.json").write_text(json.dumps(cs))
    p, _ = variant(base_run, tmp_path, drop=(3000, 3300), node_view=lossy)
    assert p.returncode == 1, p.stdout
    assert "BUS ERRORS" in p.stdout and "HIL FAILED" in p.stdout


def test_a_corrupt_frame_is_never_capture_loss(base_run, tmp_path):
    p, _ = variant(base_run, tmp_path, drop=(3000, 3100), corrupt_line=5000)
    assert p.returncode == 1, p.stdout
    assert "1 corrupt" in p.stdout


def test_capture_with_more_frames_than_were_sent_fails(base_run, tmp_path):
    def fewer_sent(run):
        ss = json.loads((run / "sim_stats.json").read_text())
        ss["tx_frames"] -= 5
        (run / "sim_stats.json").write_text(json.dumps(ss))
    p, _ = variant(base_run, tmp_path, node_view=fewer_sent)
    assert p.returncode == 1, p.stdout
