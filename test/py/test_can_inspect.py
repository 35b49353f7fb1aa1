"""hyqtools.can_inspect tells the truth: logs with known, planted defects --
each kind of bad frame is found and counted once; a capture with gaps is
reported as lossy (with the exact count) and not as bus errors; the bus load
comes from time stamps and frame lengths on the wire (stuff bits counted),
so a lossy capture cannot inflate it; CAN FD and classic frames are told
apart and checked against the DBC; the MACs of an authenticated bus are
checked with the key."""
import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
import can_attacker as A
from hyqtools.can import budget, capture, dbc, e2e
from hyqtools.can import wire as can_wire
from hyqtools.lib import firmware_params

CTRL, PY = REPO / "hyq_ctrl", REPO / ".venv" / "bin" / "python"
KEY_HEX = "8f1e2d3c4b5a69788796a5b4c3d2e1f0"
DB = dbc.load_db()
BY_NAME = {m.name: m for m in DB.messages}


def vbus_log(d, *args):
    log = d / "frames.log"
    subprocess.run([str(CTRL), "--hal=vbus:log=%s" % log, "--mode=target", "--duration=1.5", "--out=%s" % (d / "t"),
                    "--no-plots", "--quiet", *args], check=True, capture_output=True, cwd=str(REPO))
    return [(t, arb, bytes(data), fd, brs) for t, arb, data, _e, _r, _x, fd, brs in
            capture.read_log(str(log), fd=True)]


@pytest.fixture(scope="module")
def plain(tmp_path_factory):
    return vbus_log(tmp_path_factory.mktemp("plain"))


@pytest.fixture(scope="module")
def secured(tmp_path_factory):
    d = tmp_path_factory.mktemp("secured")
    key = A.write_key(d / "bus.hex", KEY_HEX)
    return vbus_log(d, "--bus-auth=%s" % key), key


def write_log(path, rows):
    with open(path, "w") as f:
        for t, arb, data, fd, brs in rows:
            sep = "##%d" % (1 if brs else 0) if fd else "#"
            f.write("(%.6f) vcan0 %03X%s%s\n" % (t, arb, sep, data.hex().upper()))


def inspect(tmp_path, rows, *args):
    log = tmp_path / "x.log"
    write_log(log, rows)
    p = subprocess.run([str(PY), "-m", "hyqtools.can_inspect", str(log), "--check", "--json",
                        str(tmp_path / "r.json"), *args], capture_output=True, text=True, cwd=str(REPO))
    return p, json.loads((tmp_path / "r.json").read_text())


def test_clean_log_has_no_errors_and_its_measured_load(plain, tmp_path):
    p, r = inspect(tmp_path, plain)
    assert p.returncode == 0, p.stdout
    assert r["errors"] == 0 and not r["lossy"] and r["missing_frames"] == 0
    assert r["mode"] == "plain" and r["format"] == {"classic": len(plain)}
    assert r["syncs"] == r["ticks_spanned"] == 375
    b = budget.dbc_budget(DB)
    # the vbus log's time stamps are the lock-step's virtual 4 ms ticks: both views agree,
    # between the no-stuffing and the worst-case budget
    assert b["load_nominal_pct"] < r["bus_load_pct"] < b["load_worst_pct"]
    assert abs(r["bus_load_pct"] - r["bus_load_at_250hz_pct"]) < 0.2
    sync = next(m for m in r["messages"] if m["name"] == "SYNC")
    assert abs(sync["rate_hz"] - firmware_params.TICK_HZ) < 0.5
    assert "errors: 0" in p.stdout


def test_each_planted_defect_is_found_once(plain, tmp_path):
    rows = list(plain)
    pos = [i for i, row in enumerate(rows) if row[1] == 0x023]             # ENC_POS_LF, one per tick
    t, a, d, fd, brs = rows[pos[40]]

    def at(i, j):  # frame j put on the bus again at frame i's time
        return (rows[i][0],) + rows[j][1:]

    plant = {
        pos[40]: [(t, a, bytes([d[0] ^ 0x01]) + d[1:], fd, brs)],          # corrupted: CRC
        pos[80]: [rows[pos[80]], at(pos[80], pos[75])],                         # replayed 5 ticks late: stale
        pos[150]: [rows[pos[150]], at(pos[150], pos[110])],                         # replayed 40 ticks late: CRC
        pos[200]: [rows[pos[200]], rows[pos[200]]],                         # duplicated: repeated
        pos[250]: [rows[pos[250]], (t, 0x7FF, b"\x00\x01", False, False)],  # unknown id
        pos[300]: [(t, a, d[:-1], fd, brs)],                                # wrong length
        pos[340]: [rows[pos[340]], (t, a, d, True, True)],                  # CAN FD on a classic message
    }
    out = []
    for i, row in enumerate(rows):
        out += plant.get(i, [row])
    p, r = inspect(tmp_path, out)
    assert p.returncode == 1
    assert (r["crc_errors"], r["stale"], r["repeated"], r["bad_length"]) == (2, 1, 1, 2), r
    assert r["unknown_ids"] == {"0x7FF": 1} and r["wrong_format"] == 0 and r["bad_mac"] == 0
    assert r["errors"] == 7
    # the corrupted and the cut frame take their tick's place: two ENC_POS_LF frames missing
    assert r["missing_frames"] == 2 and r["lossy"]
    enc = next(m for m in r["messages"] if m["name"] == "ENC_POS_LF")
    assert enc["crc_errors"] == 2 and enc["stale"] == 1 and enc["missing"] == 2


def test_a_lossy_capture_is_lossy_not_erroneous_and_its_load_not_inflated(plain, tmp_path):
    """Every third frame dropped (as candump in an overloaded VM does), SYNCs
    included: no error, the exact number missing, and the load per tick not
    inflated (it used to be computed from the number of SYNCs captured)."""
    _, clean = inspect(tmp_path, plain)
    kept = [row for i, row in enumerate(plain) if i % 3 != 1]
    p, r = inspect(tmp_path, kept)
    assert p.returncode == 0 and r["errors"] == 0, p.stdout
    assert r["lossy"] and "LOSSY" in p.stdout
    # exactly the frames dropped between a message's first and last kept frame
    want = 0
    for m in DB.messages:
        idx = [i for i, row in enumerate(plain) if row[1] == m.frame_id]
        kept_idx = [i for i in idx if i % 3 != 1]
        if kept_idx:
            want += sum(1 for i in idx if kept_idx[0] < i < kept_idx[-1] and i % 3 == 1)
    assert r["missing_frames"] == want
    assert r["ticks_spanned"] == 375 > r["syncs"]
    assert r["bus_load_at_250hz_pct"] < clean["bus_load_at_250hz_pct"]
    assert abs(r["bus_load_at_250hz_pct"] - clean["bus_load_at_250hz_pct"] * len(kept) / len(plain)) < 1.5
    p, r = inspect(tmp_path, kept, "--max-missing", "10")
    assert p.returncode == 1                                # when the caller says loss matters


def forged_secured_log(rows):
    """The authenticated log with a forged knee angle (a valid E2E CRC: anyone
    can compute it) and a classic frame on the FD bus."""
    i = next(i for i, row in enumerate(rows) if row[1] == 0x023 and i > 1000)
    t, a, d, fd, brs = rows[i]
    m = BY_NAME["ENC_POS_LF"]
    pl = bytearray(d[:m.length])
    pl[7] ^= 0x20
    tick = next(e2e.get_bits(x[2], 16, 24) for x in reversed(rows[:i]) if x[1] == 0x001)
    pl[0] = e2e.e2e_crc(pl, m.dbc.attributes["E2E_DataID"].value, tick)
    return rows[:i] + [(t, a, bytes(pl) + d[m.length:], fd, brs)] + rows[i + 1:i + 40] + \
        [(t, 0x022, rows[i + 1][2][:8], False, False)] + rows[i + 40:]


def test_authenticated_log_is_told_apart_and_a_forgery_needs_the_key(secured, tmp_path):
    rows, _key = secured
    p, r = inspect(tmp_path, rows)
    assert r["mode"] == "secured" and not r["mac_checked"] and r["format"] == {"fd_brs": len(rows)}
    b = budget.dbc_budget(DB, secured=True)
    assert b["load_nominal_pct"] < r["bus_load_pct"] < b["load_worst_pct"]
    p, r = inspect(tmp_path, forged_secured_log(rows))   # without the key: the forgery cannot be seen
    assert r["bad_mac"] == 0 and r["wrong_format"] == 1 and "MACs not checked" in p.stdout


def test_authenticated_log_macs_checked_and_a_forgery_found(secured, tmp_path):
    rows, key = secured
    p, r = inspect(tmp_path, rows, "--bus-auth", str(key))
    assert p.returncode == 0 and r["errors"] == 0 and r["mode"] == "secured" and r["mac_checked"]
    assert "MACs checked" in p.stdout
    p, r = inspect(tmp_path, forged_secured_log(rows), "--bus-auth", str(key))
    assert p.returncode == 1 and r["bad_mac"] == 1 and r["wrong_format"] == 1 and r["crc_errors"] == 0


def test_frame_lengths_on_the_wire():
    """Exact stuffing lies between no stuff bits and the worst case; an FD
    frame with bit-rate switching puts its payload in the data phase."""
    import random
    rnd = random.Random(5)
    for n in (0, 1, 5, 8):
        for _ in range(50):
            data = bytes(rnd.randrange(256) for _ in range(n))
            nom, dat = can_wire.frame_bits(rnd.randrange(0x800), data)
            assert dat == 0 and can_wire.frame_bits_nominal(n)[0] <= nom <= can_wire.frame_bits_worst(n)[0]
    for n in (8, 16, 64):
        data = bytes(rnd.randrange(256) for _ in range(n))
        nom, dat = can_wire.frame_bits(0x123, data, fd=True, brs=True)
        wn, wd = can_wire.frame_bits_worst(n, fd=True)
        assert 30 <= nom <= wn and can_wire.frame_bits_nominal(n, fd=True)[1] <= dat <= wd
        assert sum(can_wire.frame_bits(0x123, data, fd=True)) == nom + dat      # the same bits, one rate
    assert can_wire.frame_bits(0, b"\x00" * 8)[0] > can_wire.frame_bits(0x555, b"\x55" * 8)[0]


def test_budget_prints_classic_and_fd():
    p = subprocess.run([str(PY), "-m", "hyqtools.can_inspect", "--budget"], capture_output=True, text=True)
    assert p.returncode == 0
    assert "plain bus, classic CAN at 1000000 bit/s" in p.stdout and "no bit-rate switch" in p.stdout


def test_reads_asc_and_blf_and_plots(plain, tmp_path):
    import can
    msgs = [can.Message(timestamp=t, arbitration_id=a, data=d, is_extended_id=False) for t, a, d, _f, _b in plain[:2000]]
    for suffix in (".asc", ".blf"):
        path = tmp_path / ("x" + suffix)
        with can.Logger(str(path)) as lg:
            for m in msgs:
                lg.on_message_received(m)
        plot = ["--plot", "ENC_POS_LF.PosHFE", "--plot-out", str(tmp_path / "p.png")] if suffix == ".asc" else []
        p = subprocess.run([str(PY), "-m", "hyqtools.can_inspect", str(path), "--json",
                            str(tmp_path / "r.json"), *plot], capture_output=True, text=True)
        assert p.returncode == 0, p.stderr
        r = json.loads((tmp_path / "r.json").read_text())
        assert r["frames"] == 2000 and r["crc_errors"] == 0 and not r["unknown_ids"], suffix
    assert (tmp_path / "p.png").stat().st_size > 1000
    p = subprocess.run([str(PY), "-m", "hyqtools.can_inspect", str(path), "--plot", "NOPE.X"],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "NOPE.X" in p.stderr


def test_a_node_answer_captured_before_its_sync_is_not_an_error(plain, tmp_path):
    """Seen on a real vcan in the VM under load (4 in 86,468 frames): a node's
    answer to SYNC(k) captured just before SYNC(k). The SYNC is still fresh
    (it is judged against the last SYNC, not against the newest tick seen)."""
    rows = list(plain)
    sync = BY_NAME["SYNC"].frame_id
    ctrl_ids = {m.frame_id for m in DB.messages if m.senders == ["CTRL"]}
    swapped = 0
    for i in range(len(rows) - 1):
        if swapped < 3 and i > 200 and rows[i][1] == sync and rows[i + 1][1] not in ctrl_ids:
            rows[i], rows[i + 1] = rows[i + 1], rows[i]
            swapped += 1
    assert swapped == 3
    p, r = inspect(tmp_path, rows)
    assert p.returncode == 0, p.stdout + p.stderr
    assert r["errors"] == 0 and r["lost"] == 0 and r["stale"] == 0


def test_a_node_answer_captured_after_the_next_sync_is_late_not_stale(plain, tmp_path):
    """Seen on a real vcan in the VM under load (2 in 86,468 frames): a node's
    frame of tick k captured after SYNC(k+1). One tick late is not a replay;
    the same frame again is still a repeat."""
    rows = list(plain)
    sync = BY_NAME["SYNC"].frame_id
    th = BY_NAME["TRUNK_HEIGHT"].frame_id
    i = next(i for i in range(300, len(rows)) if rows[i][1] == th)
    j = next(j for j in range(i + 1, len(rows)) if rows[j][1] == sync)
    late = rows[:i] + rows[i + 1:j + 1] + [rows[i]] + rows[j + 1:]
    p, r = inspect(tmp_path, late)
    assert p.returncode == 0, p.stdout + p.stderr
    assert r["errors"] == 0 and r["stale"] == 0
    again = late[:j + 1] + [rows[i]] + late[j + 1:]                    # and once more: a replay
    p, r = inspect(tmp_path, again)
    assert r["repeated"] == 1 and r["errors"] == 1


def test_a_replay_of_an_earlier_tick_is_a_replay_not_loss(plain, tmp_path):
    """Three ENC_POS_LF frames put on the bus again one tick later (as an attacker
    replaying the last tick does): three replays, nothing missing.  The sequence
    check used to read each as a jump of 2**24 - 1 ticks: 50 million frames missing."""
    rows = list(plain)
    pos = [i for i, row in enumerate(rows) if row[1] == 0x023]
    plant = {pos[k]: [rows[pos[k]], (rows[pos[k]][0],) + rows[pos[k - 1]][1:]] for k in (60, 120, 180)}
    out = []
    for i, row in enumerate(rows):
        out += plant.get(i, [row])
    p, r = inspect(tmp_path, out)
    assert p.returncode == 1
    assert r["replayed"] == 3 and r["errors"] == 3 and r["stale"] == 0 and r["crc_errors"] == 0, r
    assert r["missing_frames"] == 0 and not r["lossy"] and r["counter_gaps"] == 0
    assert "replayed 3" in p.stdout


def test_a_wrong_key_is_named_as_mac_failures(secured, tmp_path):
    """Every frame of an authenticated capture checked with another key: each one a
    MAC failure (not a CRC error: they were 15,991 of them), and said so."""
    rows, _key = secured
    other = A.write_key(tmp_path / "other.hex", "00112233445566778899aabbccddeeff")
    p, r = inspect(tmp_path, rows, "--bus-auth", str(other))
    assert p.returncode == 1
    assert r["bad_mac"] == len(rows) and r["crc_errors"] == 0 and r["errors"] == len(rows), r
    assert "wrong key" in p.stdout


def test_a_mixed_capture_is_judged_frame_by_frame(secured, tmp_path):
    """One classic frame at the start of an FD capture is one wrong-format frame,
    with or without the key (it used to decide the bus's form: every frame wrong)."""
    rows, key = secured
    t, a, d, _fd, _brs = rows[3]
    m = next(m for m in DB.messages if m.frame_id == a)
    mixed = [(rows[0][0] - 0.001, a, d[:m.length], False, False)] + rows
    for args in ([], ["--bus-auth", str(key)]):
        p, r = inspect(tmp_path, mixed, *args)
        assert r["mode"] == "secured" and r["wrong_format"] == 1 and r["errors"] == 1, (args, r)
        assert r["forms"] == {"plain": 1, "secured": len(rows)}


def test_a_session_capture_is_checked_under_its_session_key(secured, tmp_path):
    """With the bus key, a capture holding the session handshake: the session key derived from its
    nonces (the nodes' and the controller's, as can_attacker.py reads them) and every frame judged --
    the handshake's SESSION_CTRL under the bus key, everything else under the session key -- with no
    error.  (can_inspect used to leave such a capture's MACs unchecked.)"""
    rows, key = secured
    p, r = inspect(tmp_path, rows, "--bus-auth", str(key))
    assert p.returncode == 0, p.stdout
    assert r["session_keyed"] and r["mac_checked"] and r["errors"] == 0 and r["frames"] == len(rows), r
    frames = [A.Frame(0, a, d, fd, brs) for _t, a, d, fd, brs in rows]
    nonce = {f.msg.name: A.nonce_of(f).hex() for f in frames if f.msg.name.startswith("SESSION_")}
    assert r["sessions"] == [{"nonce_ctrl": nonce["SESSION_CTRL"], "nonce_nodes": nonce["SESSION_NODES"],
                              "key_derived": True, "frames": len(rows), "errors": 0, "bad_mac": 0, "replayed": 0}]
    assert "MACs checked (each session under the key its handshake gives)" in p.stdout


def forge_nonce(row):
    """A SESSION_* frame with one nonce bit flipped and its E2E CRC made valid again, as anyone on
    the bus can: its MAC (which needs the key) no longer fits."""
    t, a, d, fd, brs = row
    m = next(m for m in DB.messages if m.frame_id == a)
    pl = bytearray(d[:m.length])
    pl[4] ^= 0x10
    pl[0] = e2e.e2e_crc(pl, m.dbc.attributes["E2E_DataID"].value, 0)
    return (t, a, bytes(pl) + d[m.length:], fd, brs)


def test_a_corrupted_handshake_is_named_and_does_not_key_the_session(secured, tmp_path):
    """A forged answer (SESSION_NODES, another nonce, valid CRC) before the genuine one: one MAC
    failure, and the session keyed by the genuine answer, every other frame checked.  The
    controller's SESSION_CTRL forged in place of the genuine one: no authentic nonce, so no session
    key -- every frame a MAC failure, and the report says the handshake did not check."""
    rows, key = secured
    i = next(i for i, row in enumerate(rows) if row[1] == BY_NAME["SESSION_NODES"].frame_id)
    p, r = inspect(tmp_path, rows[:i] + [forge_nonce(rows[i])] + rows[i:], "--bus-auth", str(key))
    assert p.returncode == 1
    assert r["bad_mac"] == r["errors"] == 1 and r["crc_errors"] == 0, r
    assert next(m for m in r["messages"] if m["name"] == "SESSION_NODES")["bad_mac"] == 1
    assert len(r["sessions"]) == 1 and r["sessions"][0]["nonce_nodes"] == A.nonce_of(A.Frame(0, *rows[i][1:3])).hex()
    j = next(i for i, row in enumerate(rows) if row[1] == BY_NAME["SESSION_CTRL"].frame_id)
    p, r = inspect(tmp_path, rows[:j] + [forge_nonce(rows[j])] + rows[j + 1:], "--bus-auth", str(key))
    assert r["bad_mac"] == r["errors"] == len(rows) and r["crc_errors"] == 0 and r["sessions"] == [], r
    assert "no session handshake checked" in p.stdout


@pytest.fixture(scope="module")
def two_sessions(secured, tmp_path_factory):
    """Two authenticated trials with the same key and seed, one capture: the same frames but for
    their MACs (each session's nonces, so its key, are new)."""
    rows_a, key = secured
    d = tmp_path_factory.mktemp("secured_b")
    rows_b = vbus_log(d, "--bus-auth=%s" % A.write_key(d / "bus.hex", KEY_HEX))
    t0 = rows_a[-1][0] + 1.0
    return rows_a, [(row[0] + t0,) + row[1:] for row in rows_b], key


def test_a_capture_of_two_sessions_is_judged_per_session(two_sessions, tmp_path):
    """Two sessions back to back: each keyed by its own handshake, each starting at tick 0 (not
    stale against the first), no error.  Then the cross-session replays: session A's frames put into
    session B right after B's frame of the same tick (the same payload and CRC: only the MAC
    differs) and of the tick after -- MAC failures of session B; A's SESSION_CTRL sent again in B (its
    MAC holds: the bus key) -- a replay, its nonce is A's."""
    rows_a, rows_b, key = two_sessions
    p, r = inspect(tmp_path, rows_a + rows_b, "--bus-auth", str(key))
    assert p.returncode == 0 and r["errors"] == 0, p.stdout
    assert [s["frames"] for s in r["sessions"]] == [len(rows_a), len(rows_b)]
    assert r["sessions"][0]["nonce_ctrl"] != r["sessions"][1]["nonce_ctrl"]
    assert r["ticks_spanned"] == 2 * 375
    enc = BY_NAME["ENC_POS_LF"].frame_id
    pos_a = [i for i, row in enumerate(rows_a) if row[1] == enc]
    pos_b = [i for i, row in enumerate(rows_b) if row[1] == enc]
    assert rows_a[pos_a[100]][2][:8] == rows_b[pos_b[100]][2][:8]           # the same payload, CRC included
    ctrl_a = next(row for row in rows_a if row[1] == BY_NAME["SESSION_CTRL"].frame_id)
    plant = {pos_b[100]: [rows_a[pos_a[100]]], pos_b[200]: [rows_a[pos_a[199]]], pos_b[300]: [ctrl_a]}
    out = []
    for i, row in enumerate(rows_b):
        out += [row] + [(row[0],) + extra[1:] for extra in plant.get(i, [])]
    p, r = inspect(tmp_path, rows_a + out, "--bus-auth", str(key))
    assert p.returncode == 1
    a, b = r["sessions"]
    assert a["errors"] == 0 and (b["bad_mac"], b["replayed"], b["errors"]) == (2, 1, 3), r["sessions"]
    assert r["bad_mac"] == 2 and r["replayed"] == 1 and r["errors"] == 3 and r["missing_frames"] == 0
    assert next(m for m in r["messages"] if m["name"] == "SESSION_CTRL")["replayed"] == 1
    assert "session 2" in p.stdout


def test_the_mac_covers_the_full_32_bit_tick(tmp_path):
    """SYNCs across tick 2**24, where the wire's 24-bit Tick wraps, sealed as a key holder would
    (can_attacker: the MAC over the whole 32-bit tick): every MAC checks.  One sealed over the tick's
    low 24 bits only (what can_inspect used to compute) is a MAC failure."""
    key = bytes.fromhex(KEY_HEX)
    m = BY_NAME["SYNC"]
    ticks = range((1 << 24) - 3, (1 << 24) + 3)
    frames = [A.seal(m, {"Tick": k & 0xFFFFFF}, k, k, key) for k in ticks]
    rows = [(0.004 * i, f.arb, f.data, True, True) for i, f in enumerate(frames)]
    keyfile = A.write_key(tmp_path / "bus.hex", KEY_HEX)
    p, r = inspect(tmp_path, rows, "--bus-auth", str(keyfile))
    assert p.returncode == 0 and r["errors"] == 0 and r["syncs"] == r["ticks_spanned"] == 6, p.stdout
    k = (1 << 24) + 3
    short = A.seal(m, {"Tick": k & 0xFFFFFF}, k & 0xFFFFFF, k, key)         # the MAC over 24 bits
    p, r = inspect(tmp_path, rows + [(0.004 * 6, short.arb, short.data, True, True)], "--bus-auth", str(keyfile))
    assert r["bad_mac"] == r["errors"] == 1, r
