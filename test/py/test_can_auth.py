"""--bus-auth on the host (vbus; over a real vcan: test_can_vcan.py): an
authenticated trial is bit for bit the plain one, every frame on the wire is
a CAN FD frame whose MAC checks with the key (cryptography's AES-CMAC, a third
implementation next to OpenSSL's and the firmware's), bad key files and
mismatched ends fail at start-up with one line and exit 2, and the key is
never written anywhere."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
import can_attacker as A
from hyqtools.lib import firmware_params
from hyqtools.lib import trial_log as hyq_log

CTRL, SIM = REPO / "hyq_ctrl", REPO / "hyq_sim"
KEY_HEX = "5c0f1e2d3a4b59687786950403b2c1d0"


@pytest.fixture()
def key(tmp_path):
    return A.write_key(tmp_path / "bus.hex", KEY_HEX)


def trial(tmp_path, name, *args, rc=0, duration="2"):
    out = tmp_path / name
    p = subprocess.run([str(CTRL), "--mode=target", "--duration=" + duration, "--out=%s" % out, "--no-plots",
                        "--quiet", *args], capture_output=True, text=True, timeout=300, cwd=str(REPO))
    assert p.returncode == rc, p.stderr
    return p, out


def ticks(trial_dir):
    ev, _, _ = hyq_log.iter_events(str(Path(trial_dir) / "trial.lcmlog"))
    return [d for ch, d in ev if ch == "HYQ_TICK"]


def test_authenticated_trial_is_the_plain_trial_and_every_mac_checks(tmp_path, key):
    """Every frame on the wire is CAN FD with its MAC, checked here by a third
    implementation (cryptography's AES-CMAC, can_attacker.py) from the
    protocol's description: SESSION_CTRL under the bus key, every other frame
    under the session key derived from the two nonces of the log's handshake,
    over the full 32-bit tick."""
    log, stats = tmp_path / "frames.log", tmp_path / "stats.json"
    trial(tmp_path, "plain", "--hal=vbus")
    p, out = trial(tmp_path, "auth", "--hal=vbus:log=%s,stats=%s" % (log, stats), "--bus-auth=%s" % key)
    assert ticks(out) == ticks(tmp_path / "plain")
    s = json.loads(stats.read_text())
    assert s["rejected"] == 0 and s["nodes"]["rejected"] == 0 and s["timeouts"] == 0
    frames = A.read_log(log)
    k = bytes.fromhex(KEY_HEX)
    ks = A.session_keys_of(frames, k)
    assert ks != k
    n = 0
    for f in frames:
        m = f.msg
        assert f.fd and f.brs and len(f.data) == 16, m.name          # every frame CAN FD, bit-rate switch
        payload, mac, pad = f.data[:m.length], f.data[m.length:m.length + A.MAC_LEN], f.data[m.length + A.MAC_LEN:]
        vals = m.decode(payload, decode_choices=False)
        tick = vals["Tick"] if m.name == "ARM" else f.tick
        assert mac == A.frame_mac(k if m.name == "SESSION_CTRL" else ks, f.arb, payload, tick), m.name
        assert pad == bytes(len(pad))
        n += 1
    assert n > 2 * int(firmware_params.TICK_HZ) * 17     # a 2 s trial, 17 frames a tick
    assert [f.msg.name for f in frames[:2]] == ["SESSION_CTRL", "SESSION_NODES"]
    for f in (out / "summary.json", stats, log, out / "trial.lcmlog"):   # never the key, in any form
        raw = f.read_bytes()
        assert KEY_HEX.encode() not in raw.lower() and bytes.fromhex(KEY_HEX) not in raw, f
        assert ks not in raw and ks.hex().encode() not in raw.lower(), f
    assert KEY_HEX not in p.stderr + p.stdout
    assert json.loads((out / "summary.json").read_text())["hal_health"]["bus_authenticated"] is True
    assert json.loads((tmp_path / "plain" / "summary.json").read_text())["hal_health"]["bus_authenticated"] is False


def test_every_session_has_new_nonces_and_a_new_key(tmp_path, key):
    """Two trials with the same key and seed: the same trial bit for bit, but
    each with its own nonces (getrandom, not the seed) and so its own session
    key: no authenticated frame of one is a frame of the other."""
    logs = []
    for name in ("a", "b"):
        log = tmp_path / (name + ".log")
        trial(tmp_path, name, "--hal=vbus:log=%s" % log, "--bus-auth=%s" % key, duration="0.5")
        logs.append(A.read_log(log))
    assert ticks(tmp_path / "a") == ticks(tmp_path / "b")
    k = bytes.fromhex(KEY_HEX)
    assert A.session_keys_of(logs[0], k) != A.session_keys_of(logs[1], k)
    assert not {f.data for f in logs[0]} & {f.data for f in logs[1]}


def test_the_backends_auth_argument_is_bus_auth(tmp_path, key):
    """--hal=vbus:auth=KEYFILE configures the backend's key as --bus-auth=KEYFILE does."""
    sa, sb = tmp_path / "a.json", tmp_path / "b.json"
    _, a = trial(tmp_path, "a", "--hal=vbus:stats=%s" % sa, "--bus-auth=%s" % key)
    _, b = trial(tmp_path, "b", "--hal=vbus:stats=%s,auth=%s" % (sb, key))
    assert ticks(a) == ticks(b)
    stats = [json.loads(f.read_text()) for f in (sa, sb)]
    assert stats[0] == stats[1] and stats[0]["rejected"] == 0 and stats[0]["accepted"] > 0
    trial(tmp_path, "w", "--hal=vbus:nodes-key=none,auth=%s" % key, rc=2)  # it authenticates: the plain nodes refuse


def test_replays_under_authentication_are_rejected(tmp_path, key):
    _, a = trial(tmp_path, "a", "--hal=vbus", "--bus-auth=%s" % key, "--fault=replay:1:0.5")
    _, b = trial(tmp_path, "b", "--hal=vbus", "--bus-auth=%s" % key)
    assert ticks(a) == ticks(b)
    h = json.loads((a / "summary.json").read_text())["hal_health"]
    assert h["frames_replayed"] > 0 and h["frames_rejected"] == h["frames_replayed"]
    assert "FRAME_FLOOD" in {f["name"] for f in h["faults"]}


@pytest.mark.parametrize("name, content, mode, needle", [
    ("k.hex", b"abc\n", 0o600, "the file has 4 bytes"), ("k.hex", b"0" * 32, 0o600, "all zeros"),
    ("k.hex", b"zz" * 16, 0o600, "other characters"), ("k.hex", None, 0o600, "cannot read the key file"),
    ("k.hex", b"0123456789abcdef", 0o600, "32 hexadecimal digits; the file has 16 bytes"),
    ("k", b"0123456789abcdef", 0o600, "name the key file KEY.hex"),      # never guessed as a raw key
    ("k.key", KEY_HEX.encode(), 0o600, "never guessed"),
    ("k.hex", KEY_HEX.encode(), 0o644, "permissions 0644 are too open"),  # as ssh refuses a private key
    ("k.hex", KEY_HEX.encode(), 0o666, "chmod 600"), ("k.bin", bytes(range(1, 17)), 0o777, "permissions 0777"),
])
def test_bad_key_files_are_one_line_exit_2_on_every_program(tmp_path, name, content, mode, needle):
    """hyq_ctrl, hyq_sim and can_inspect (hyqtools.can.auth.read_key) refuse the same key files."""
    path = tmp_path / name
    if content is not None:
        path.write_bytes(content)
        path.chmod(mode)
    capture = tmp_path / "empty.log"
    capture.write_text("")
    for prog, args in ((CTRL, ["--hal=vbus", "--out=%s" % tmp_path, "--quiet", "--no-plots"]),
                       (SIM, ["--bus=can:vcan0"]),
                       (sys.executable, ["-m", "hyqtools.can_inspect", str(capture)])):
        p = subprocess.run([str(prog), *args, "--bus-auth=%s" % path], capture_output=True, text=True, timeout=60)
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and needle in lines[0], (Path(prog).name, p.stderr)


def test_mismatched_ends_fail_at_start_up(tmp_path, key):
    other = A.write_key(tmp_path / "other.hex", "00112233445566778899aabbccddeeff")
    for hal, auth, needle in (("vbus:nodes-key=%s" % other, True, "different --bus-auth keys"),
                              ("vbus:nodes-key=none", True, "do not authenticate"),
                              ("vbus:nodes-key=%s" % key, False, "give hyq_ctrl the same --bus-auth")):
        args = ["--hal=" + hal] + (["--bus-auth=%s" % key] if auth else [])
        p, _ = trial(tmp_path, "x", *args, rc=2)
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1 and needle in lines[0], p.stderr
    p, _ = trial(tmp_path, "o", "--hal=ode", "--bus-auth=%s" % key, rc=2)
    assert "needs a bus backend" in p.stderr
