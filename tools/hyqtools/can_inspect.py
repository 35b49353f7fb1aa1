#!/usr/bin/env python3
"""can_inspect - traffic inspection of the HyQ bus with the DBC.

    .venv/bin/python -m hyqtools.can_inspect build/hil/candump.log            # a log: candump -l/-L .log, .asc, .blf, ...
    .venv/bin/python -m hyqtools.can_inspect --iface vcan0 --seconds 10       # live (a candump capture, then this analysis)
    .venv/bin/python -m hyqtools.can_inspect LOG --bus-auth KEYFILE           # an authenticated bus: check every MAC too
    .venv/bin/python -m hyqtools.can_inspect LOG --plot ENC_POS_LF.PosHFE LOADCELLS.GrfLF --plot-out f.png
    .venv/bin/python -m hyqtools.can_inspect LOG --check --json report.json   # exit 1 on any error
    .venv/bin/python -m hyqtools.can_inspect --budget                         # the DBC's bus-load budget, classic and CAN FD

Decodes every frame with hal/can/hyq.dbc (cantools) and checks it as a
receiver would (docs/can_protocol.md): its format against the DBC (classic
frame of the DBC's length, or -- an authenticated bus -- a CAN FD frame of the
secured length), the E2E CRC over the tick it names, the MAC (with
--bus-auth), freshness (a frame of an earlier tick is stale) and sequence
(duplicates).  Frames missing from the capture (gaps in a message's ticks or
counters) make the capture *lossy*, which is reported with the count but is
not a bus error: a capture can drop frames the receivers got (the receivers'
own counters tell).  The bus load is measured from the frames' time stamps
and their length on the wire, stuff bits counted exactly (hyqtools.can_wire);
for a lock-step log it is also given per control tick at the nominal 250 Hz.
Frames are analysed in the order of their time stamps (a capture can list
frames of two senders out of order).  Exit status: 0 ok, 1 errors found with
--check, 2 bad input.
"""
import argparse
import collections
import json
import os
import subprocess
import sys
import tempfile
import time

from hyqtools import can_wire, firmware_params
from hyqtools.paths import DBC as _DBC_PATH

DBC = str(_DBC_PATH)
TICK_HZ = firmware_params.TICK_HZ
TICK_MASK = 0xFFFFFF
LATE_TICKS = 1             # a frame may be captured this many ticks behind the bus's clock
MAX_TICK_GAP = 15000      # hal/can/hyq_can_map.h HYQ_CAN_MAX_TICK_GAP: the longest catch-up


# ---------------------------------------------------------------- E2E (profile 2 + freshness)
def _crc8_table():
    t = []
    for i in range(256):
        c = i
        for _ in range(8):
            c = ((c << 1) ^ 0x2F) & 0xFF if c & 0x80 else (c << 1) & 0xFF
        t.append(c)
    return t


_T = _crc8_table()


def crc8_autosar(data, crc=0xFF, final=True):
    """CRC-8/AUTOSAR: poly 0x2F, init 0xFF, xorout 0xFF, not reflected."""
    for b in data:
        crc = _T[crc ^ b]
    return crc ^ 0xFF if final else crc


def fv_bytes(tick):
    """The freshness value in the CRC and the MAC: the 24-bit tick, most significant byte first."""
    return bytes([(tick >> 16) & 0xFF, (tick >> 8) & 0xFF, tick & 0xFF])


def e2e_crc(payload, data_id, fv=None):
    """Byte 0 of a protected frame: AUTOSAR E2E profile 2 over bytes 1.. of
    the frame extended by the freshness value (the tick `fv`, when given),
    then DataIDList[counter]."""
    counter = payload[1] & 0x0F
    data = bytes(payload[1:]) + (fv_bytes(fv) if fv is not None else b"")
    crc = crc8_autosar(data, final=False)
    return crc8_autosar([(data_id + counter) & 0xFF], crc)


def get_bits(data, start, length):
    """Little-endian signal bits [start, start + length) of a payload (DBC @1)."""
    return (int.from_bytes(bytes(data), "little") >> start) & ((1 << length) - 1)


class Freshness:
    """How a message names its control tick: its Tick signal (SYNC, ARM: the
    whole tick; heartbeats: its low byte) or its counter (the tick mod 16, the
    messages sent once per tick)."""

    def __init__(self, msg, tick_ms):
        sig = next((s for s in msg.signals if s.name == "Tick"), None)
        self.start, self.bits = (sig.start, sig.length) if sig else (8, 4)
        self.tick_counter = (msg.cycle_time or 0) == tick_ms
        self.full = self.bits >= 24

    def candidates(self, data, tick):
        """The ticks this frame may belong to, seen from a bus whose clock is at
        `tick`: the one named in full, or the nearest ticks at or below and
        above with the named low bits (a capture may have missed SYNCs)."""
        low = get_bits(data, self.start, self.bits)
        if self.full:
            return [low & TICK_MASK]
        mod = 1 << self.bits
        below = (tick - ((tick - low) % mod)) & TICK_MASK
        return [below, (below + mod) & TICK_MASK]


def load_db(path=DBC):
    import cantools
    return cantools.database.load_file(path)


def data_id(msg):
    return msg.dbc.attributes["E2E_DataID"].value


def bitrate(db):
    return db.dbc.attributes["Baudrate"].value


def fd_bitrate(db):
    return db.dbc.attributes["BaudrateCANFD"].value


def mac_length(db):
    return db.dbc.attributes["SecOC_MacLength"].value


def secured_length(db, msg):
    """--bus-auth: the CAN FD length of the authenticated frame (payload + MAC, padded)."""
    return can_wire.fd_length(msg.length + mac_length(db))


def read_key(path):
    """A --bus-auth key file: 16 raw bytes or 32 hex digits (hal/can/can_auth.h)."""
    raw = open(path, "rb").read()
    if len(raw) == 16:
        return raw
    text = raw.strip()
    try:
        key = bytes.fromhex(text.decode("ascii"))
    except (UnicodeDecodeError, ValueError):
        key = b""
    if len(key) != 16:
        raise ValueError("expected a 128-bit key: 16 raw bytes or 32 hexadecimal digits")
    return key


_CMAC = {}


def frame_mac(key, arb_id, payload, tick, n):
    """The truncated AES-CMAC of an authenticated frame (cryptography's CMAC)."""
    if key not in _CMAC:
        from cryptography.hazmat.primitives.ciphers import algorithms
        from cryptography.hazmat.primitives.cmac import CMAC
        _CMAC[key] = CMAC(algorithms.AES(key))
    c = _CMAC[key].copy()
    c.update(arb_id.to_bytes(2, "big") + bytes(payload) + fv_bytes(tick))
    return c.finalize()[:n]


# ---------------------------------------------------------------- bus load (the DBC's budget)
def frame_bits(n_bytes, worst=True):
    """Bits on the wire of a classic CAN 2.0A data frame with n data bytes,
    with the 3-bit intermission; worst case: the most stuff bits."""
    return (can_wire.frame_bits_worst if worst else can_wire.frame_bits_nominal)(n_bytes)[0]


def dbc_budget(db, secured=False, data_rate=None):
    """Bus load the DBC schedule needs: every message at its GenMsgCycleTime
    (event messages, cycle 0, excluded), and the worst single control tick
    (heartbeats are staggered: at most one per tick).  secured: every frame
    as the authenticated CAN FD frame of --bus-auth, its data phase at
    data_rate (default: the DBC's BaudrateCANFD; = the nominal rate: no
    bit-rate switch)."""
    rate = bitrate(db)
    drate = data_rate or fd_bitrate(db)
    rows, s_worst, s_nom, tick_worst, hb_max = [], 0.0, 0.0, 0.0, 0.0
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        cyc = m.cycle_time or 0
        hz = 1000.0 / cyc if cyc else 0.0
        n = secured_length(db, m) if secured else m.length
        w = can_wire.seconds(can_wire.frame_bits_worst(n, secured), rate, drate)
        nom = can_wire.seconds(can_wire.frame_bits_nominal(n, secured), rate, drate)
        rows.append({"name": m.name, "id": m.frame_id, "dlc": n, "fd": secured, "cycle_ms": cyc, "hz": hz,
                     "bits_nominal": round(nom * rate), "bits_worst": round(w * rate),
                     "us_nominal": nom * 1e6, "us_worst": w * 1e6})
        s_worst += hz * w
        s_nom += hz * nom
        if cyc and cyc * TICK_HZ / 1000.0 <= 1.0:
            tick_worst += w
        elif cyc:
            hb_max = max(hb_max, w)
    tick_s = 1.0 / TICK_HZ
    per_tick = [r for r in rows if r["cycle_ms"] and r["cycle_ms"] * TICK_HZ / 1000.0 <= 1.0]
    return {
        "bitrate": rate, "data_bitrate": drate if secured else rate, "secured": secured,
        "load_worst_pct": 100.0 * s_worst, "load_nominal_pct": 100.0 * s_nom,
        "worst_tick_bits": round((tick_worst + hb_max) * rate),
        "worst_tick_us": (tick_worst + hb_max) * 1e6,
        "worst_tick_pct": 100.0 * (tick_worst + hb_max) / tick_s,
        "bytes_per_tick": sum(r["dlc"] for r in per_tick),
        "frames_per_tick": len(per_tick),
        "messages": rows,
    }


# ---------------------------------------------------------------- analysis
class Inspector:
    """Checks a stream of frames as the bus's receivers would, and measures it."""

    def __init__(self, db, plot_signals=(), key=None):
        self.db = db
        self.by_id = {m.frame_id: m for m in db.messages}
        self.ids = {m.frame_id: data_id(m) for m in db.messages}
        tick_ms = db.get_message_by_name("SYNC").cycle_time
        self.fresh = {m.frame_id: Freshness(m, tick_ms) for m in db.messages}
        self.secured_len = {m.frame_id: secured_length(db, m) for m in db.messages}
        self.mac_len = mac_length(db)
        self.key = key
        self.rate, self.fd_rate = bitrate(db), fd_bitrate(db)
        self.tick = 0                               # the bus's clock: the newest tick a valid frame named
        self.sync_tick = 0                          # the last SYNC's tick
        self.tick_first = self.tick_last = None     # the SYNC ticks the capture spans
        self.syncs_seen = 0
        self.count = collections.Counter()
        self.first, self.last = {}, {}
        self.last_counter, self.last_tick = {}, {}
        self.err = {k: collections.Counter() for k in (
            "crc_errors", "bad_mac", "stale", "repeated", "bad_length", "wrong_format", "decode_errors")}
        self.gaps = collections.Counter()           # a message's ticks (counters) jumped: frames missing
        self.missing = collections.Counter()        # how many
        self.unknown = collections.Counter()
        self.forms = collections.Counter()          # plain / secured frames of DBC messages
        self.formats = collections.Counter()        # classic / fd / fd_brs, every frame
        self.error_frames = 0
        self.pending = []                           # CRC not matched near the clock: wait for the next SYNC
        self.after_gap = collections.Counter()      # ... and matched from it: frames after a capture gap
        self.mode = "secured" if key else None      # plain or secured: the first DBC frame decides
        self.t0 = self.t1 = None
        self.bus_s = 0.0                            # bus time of the frames, exact stuffing
        self.bits_worst = self.bits_nominal = 0.0   # in nominal-rate bit times
        self.frames = 0
        self.capture_dropped = 0                    # candump -d's own count (set by the caller)
        self.plot = {s: ([], []) for s in plot_signals}
        self.plot_msgs = collections.defaultdict(list)
        for s in plot_signals:
            msg, _, sig = s.partition(".")
            self.plot_msgs[msg].append((sig, s))

    def _time(self, arb_id, data, fd, brs):
        n = len(data)
        self.bus_s += can_wire.seconds(can_wire.frame_bits(arb_id, data, fd, brs), self.rate, self.fd_rate)
        drate = self.fd_rate if (fd and brs) else self.rate
        self.bits_worst += can_wire.seconds(can_wire.frame_bits_worst(n, fd), self.rate, drate) * self.rate
        self.bits_nominal += can_wire.seconds(can_wire.frame_bits_nominal(n, fd), self.rate, drate) * self.rate

    def feed(self, t, arb_id, data, extended=False, remote=False, error=False, fd=False, brs=False):
        if error:
            self.error_frames += 1                  # reported by a CAN controller: a real bus error
            return
        self.frames += 1
        self.t0 = t if self.t0 is None else self.t0
        self.t1 = t
        self.formats["fd_brs" if fd and brs else "fd" if fd else "classic"] += 1
        self._time(arb_id, data, fd, brs)
        m = None if (extended or remote) else self.by_id.get(arb_id)
        if m is None:
            self.unknown["%s0x%X" % ("x" if extended else "", arb_id)] += 1
            return
        name = m.name
        self.count[name] += 1
        self.first.setdefault(name, t)
        self.last[name] = t
        form = self._form(m, data, fd)
        if form is None:
            self.err["bad_length"][name] += 1
            return
        self.forms[form] += 1
        self.mode = self.mode or form
        if form != self.mode:
            self.err["wrong_format"][name] += 1     # classic where the bus is authenticated, or FD where not
            return
        payload = data[:m.length]
        fr = self.fresh[arb_id]
        tick = next((k for k in fr.candidates(payload, self.tick)
                     if e2e_crc(payload, self.ids[arb_id], k) == payload[0]), None)
        if tick is None:
            # No tick near the bus's clock matches: a corrupt frame, or the capture
            # lost the SYNCs before it (candump's socket overflowed). The next SYNC
            # names the tick in full and decides (_resolve_pending).
            self.pending.append((name, arb_id, payload))
            return
        if self.key and frame_mac(self.key, arb_id, payload, tick, self.mac_len) != data[m.length:m.length +
                                                                                          self.mac_len]:
            self.err["bad_mac"][name] += 1
            return
        if not self._fresh(name, tick):
            self.err["stale"][name] += 1
            return
        self._sequence(name, fr, payload, tick)
        if name in self.plot_msgs:
            try:
                vals = m.decode(bytes(payload), decode_choices=False)
            except Exception:
                self.err["decode_errors"][name] += 1
                return
            for sig, key in self.plot_msgs[name]:
                if sig in vals:
                    self.plot[key][0].append(t)
                    self.plot[key][1].append(vals[sig])

    def _form(self, m, data, fd):
        """plain (classic, the DBC's length), secured (CAN FD, the
        authenticated length, zero padding) or None."""
        n = len(data)
        if not fd and n == m.length:
            return "plain"
        if fd and n == self.secured_len[m.frame_id] and not any(data[m.length + self.mac_len:]):
            return "secured"
        return None

    def _fresh(self, name, tick):
        """Is a CRC-valid frame of `tick` fresh on this bus?  Moves the clock
        (and the span of ticks the capture covers)."""
        ahead = (tick - self.tick) & TICK_MASK
        if name == "SYNC":
            # Against the last SYNC, not the clock: on a real vcan a node's answer
            # to SYNC(k) was seen captured before SYNC(k) itself (4 in 86,468
            # frames, in the VM under load); it moved the clock to k already.
            since_sync = (tick - self.sync_tick) & TICK_MASK
            if self.syncs_seen and not 0 < since_sync <= MAX_TICK_GAP:
                return False
            self.syncs_seen += 1
            self.sync_tick = tick
            self._resolve_pending(tick)
        elif name == "ARM":
            return True                             # the controller's tick when it sent it
        elif ahead > TICK_MASK // 2:
            # A frame of an earlier tick: stale, unless it is a node's answer of
            # the tick just before, captured after the next SYNC (2 TRUNK_HEIGHT
            # frames in 86,468 of a VM HIL run under load; the controller had
            # accepted them). Its own message's ticks still have to advance
            # (_sequence), so a replay of it is still caught as a repeat.
            return (self.tick - tick) & TICK_MASK <= LATE_TICKS
        self.tick = tick                            # (a frame ahead: the capture missed the SYNC of its tick)
        self.tick_first = tick if self.tick_first is None else self.tick_first
        self.tick_last = tick
        return True

    def _resolve_pending(self, sync_tick):
        """Frames held since the clock was lost: those whose CRC matches a tick
        up to this SYNC's belong to ticks whose SYNC the capture missed
        (capture loss); the others are corrupt."""
        for name, arb_id, payload in self.pending:
            ok = any(e2e_crc(payload, self.ids[arb_id], k) == payload[0]
                     for k in self.fresh[arb_id].candidates(payload, sync_tick))
            (self.after_gap if ok else self.err["crc_errors"])[name] += 1
        self.pending = []

    def _sequence(self, name, fr, payload, tick):
        if fr.tick_counter:
            prev, self.last_tick[name] = self.last_tick.get(name), tick
            d = None if prev is None else (tick - prev) & TICK_MASK
        else:
            c = payload[1] & 0x0F
            prev, self.last_counter[name] = self.last_counter.get(name), c
            d = None if prev is None else (c - prev) & 0x0F
        if d == 0:
            self.err["repeated"][name] += 1
        elif d is not None and d != 1:
            self.gaps[name] += 1
            self.missing[name] += d - 1

    def report(self):
        dur = (self.t1 - self.t0) if self.frames > 1 else 0.0
        msgs = []
        for m in sorted(self.db.messages, key=lambda m: m.frame_id):
            n = self.count.get(m.name, 0)
            span = self.last.get(m.name, 0) - self.first.get(m.name, 0)
            row = {"name": m.name, "id": m.frame_id, "frames": n,
                   "rate_hz": (n - 1) / span if n > 1 and span > 0 else 0.0,
                   "counter_gaps": self.gaps[m.name], "missing": self.missing[m.name], "lost": self.missing[m.name]}
            row.update({k: c[m.name] for k, c in self.err.items()})
            msgs.append(row)
        tot = {k: sum(c.values()) for k, c in self.err.items()}
        tot["crc_errors"] += len(self.pending)      # no SYNC came after them to name their tick
        errors = sum(tot.values()) + sum(self.unknown.values()) + self.error_frames
        missing = sum(self.missing.values())
        ticks = (self.tick_last - self.tick_first + 1) & TICK_MASK if self.tick_first is not None else 0
        span_s = ticks / TICK_HZ                    # lock-step: the bus time the captured ticks stand for
        r = {
            "frames": self.frames, "duration_s": dur, "bitrate": self.rate, "data_bitrate": self.fd_rate,
            "mode": self.mode or "none", "mac_checked": bool(self.key),
            "format": dict(self.formats), "forms": dict(self.forms),
            "syncs": self.count.get("SYNC", 0), "ticks_spanned": ticks,
            # measured: the frames' bus time (exact stuffing) over the capture's time
            "bus_load_pct": 100.0 * self.bus_s / dur if dur > 0 else 0.0,
            "bus_load_worst_pct": 100.0 * self.bits_worst / (self.rate * dur) if dur > 0 else 0.0,
            "bus_load_nominal_pct": 100.0 * self.bits_nominal / (self.rate * dur) if dur > 0 else 0.0,
            # lock-step logs run slower or faster than the wall clock: per control
            # tick (the ticks the SYNCs span, not how many SYNCs were captured),
            # at the nominal 250 Hz, what the robot's bus would carry
            "bus_load_at_250hz_pct": 100.0 * self.bus_s / span_s if ticks else 0.0,
            "bus_load_at_250hz_worst_pct": 100.0 * self.bits_worst / (self.rate * span_s) if ticks else 0.0,
            "bus_load_at_250hz_nominal_pct": 100.0 * self.bits_nominal / (self.rate * span_s) if ticks else 0.0,
            "lossy": missing > 0, "missing_frames": missing, "lost": missing,
            "counter_gaps": sum(self.gaps.values()),
            "unknown_ids": dict(self.unknown), "error_frames": self.error_frames,
            "errors": errors, "capture_dropped": self.capture_dropped, "messages": msgs,
        }
        r.update(tot)
        # corrupt frames are never capture loss; sequence errors (repeats) and
        # gaps may be, when the capturing socket dropped frames
        r["errors_corrupt"] = (tot["crc_errors"] + tot["bad_mac"] + tot["bad_length"] + tot["wrong_format"]
                               + tot["decode_errors"] + sum(self.unknown.values()))
        r["errors_sequence"] = r["counter_gaps"] + tot["repeated"]
        r["after_capture_gap"] = sum(self.after_gap.values())
        return r


# ---------------------------------------------------------------- sources
def read_log(path, drops=None, fd=False):
    """(t, id, data, ext, rtr, err) of every frame of a log python-can can read
    (candump -l/-L .log, .asc, .blf, .csv, .trc ...); with fd=True also
    (..., is_fd, bitrate_switch).  A candump log may hold candump -d's
    "DROPCOUNT: dropped N CAN frames ..." lines: frames the capturing socket
    lost (capture loss, not the bus); they are skipped and, if drops is a
    dict, summed into drops["capture_dropped"]."""
    import can
    reader = None
    if str(path).endswith(".log"):
        import io
        kept, dropped = [], 0
        with open(path) as f:
            for line in f:
                if line.startswith("DROPCOUNT"):
                    words = line.split()
                    dropped += int(words[2]) if len(words) > 2 and words[2].isdigit() else 0
                else:
                    kept.append(line)
        if drops is not None:
            drops["capture_dropped"] = drops.get("capture_dropped", 0) + dropped
        reader = can.CanutilsLogReader(io.StringIO("".join(kept)))
    for msg in reader if reader is not None else can.LogReader(path):
        row = (msg.timestamp, msg.arbitration_id, bytes(msg.data), msg.is_extended_id,
               msg.is_remote_frame, msg.is_error_frame)
        yield row + (msg.is_fd, msg.bitrate_switch) if fd else row


def in_time_order(frames, window=256):
    """The frames in the order of their time stamps, ties as they came.  A
    capture's lines can be out of order across senders (candump on a vcan in
    a VM with two CPUs: frames of two processes reach its socket through the
    kernel's per-CPU queues), while their receive time stamps are right; a
    window of the last `window` frames puts them back in order."""
    import heapq
    heap, n = [], 0
    for fr in frames:
        heapq.heappush(heap, (fr[0], n, fr))
        n += 1
        if len(heap) > window:
            yield heapq.heappop(heap)[2]
    while heap:
        yield heapq.heappop(heap)[2]


def capture_live(iface, seconds, path):
    """Records IFACE for `seconds` with candump (C, its own socket with an 8 MiB
    receive buffer, so it keeps up with a 250 Hz lock-step even in the TCG VM)
    into `path` (candump -L format); returns the frames the kernel dropped
    before candump read them (candump -d), or None when candump is missing and
    python-can recorded instead (a receive thread; drops cannot be counted)."""
    import shutil
    if shutil.which("candump"):
        with open(path, "w") as out:
            p = subprocess.Popen(["candump", "-L", "-d", "-r", str(8 << 20), iface], stdout=out,
                                 stderr=subprocess.PIPE, text=True)
            try:
                p.wait(timeout=seconds)
            except (subprocess.TimeoutExpired, KeyboardInterrupt):   # the time is up, or Ctrl-C: the report
                stop_when_drained(p, path)
        err = p.stderr.read()
        if p.returncode not in (0, -2, 130) or "No such device" in err:
            raise OSError(err.strip() or "candump failed (%d)" % p.returncode)
        drops = {}
        for _ in read_log(path, drops):
            pass
        return drops.get("capture_dropped", 0)
    import can
    with can.Bus(interface="socketcan", channel=iface, fd=True) as bus, can.Logger(path) as lg:
        notifier = can.Notifier(bus, [lg])
        try:
            time.sleep(seconds)
        except KeyboardInterrupt:
            pass
        notifier.stop()
    return None


def stop_when_drained(p, path, quiet_s=1.0, limit_s=120.0):
    """Stops a recording candump once it has written out what its socket still
    holds: a candump starved of CPU (the TCG VM, two busy processes) falls
    behind and keeps the backlog in its receive buffer, which a stop at once
    would throw away uncounted.  Waits until the capture stops growing."""
    import signal
    end, size, since = time.time() + limit_s, -1, time.time()
    while time.time() < end and p.poll() is None:
        now = os.path.getsize(path)
        if now != size:
            size, since = now, time.time()
        elif time.time() - since >= quiet_s:
            break
        time.sleep(0.1)
    if p.poll() is None:
        p.send_signal(signal.SIGINT)                # candump flushes and exits
        p.wait(timeout=30)


# ---------------------------------------------------------------- output
def print_report(r, out=sys.stdout):
    w = out.write
    fm = r["format"]
    w("%d frames over %.3f s (%d classic, %d CAN FD of which %d with bit-rate switch): %s bus%s\n"
      % (r["frames"], r["duration_s"], fm.get("classic", 0), fm.get("fd", 0) + fm.get("fd_brs", 0),
         fm.get("fd_brs", 0), r["mode"], "" if r["mode"] != "secured" else
         (", MACs checked" if r["mac_checked"] else ", MACs not checked (give --bus-auth KEYFILE)")))
    w("bus load over the capture's time: %.1f %% (stuff bits counted), %.1f %% worst case, of %d bit/s%s\n"
      % (r["bus_load_pct"], r["bus_load_worst_pct"], r["bitrate"],
         " (data phase %d bit/s)" % r["data_bitrate"] if fm.get("fd_brs") else ""))
    if r["ticks_spanned"]:
        w("%d control ticks spanned (%d SYNC frames): at the nominal 250 Hz the bus load is %.1f %% "
          "(%.1f %% worst-case stuffing)\n" % (r["ticks_spanned"], r["syncs"], r["bus_load_at_250hz_pct"],
                                               r["bus_load_at_250hz_worst_pct"]))
    if r.get("capture_dropped"):
        w("capture: the kernel dropped %d frames before candump read them (candump -d DROPCOUNT): capture loss, "
          "not bus errors (the nodes' own counters decide: hyqtools.hil_check)\n" % r["capture_dropped"])
    if r["lossy"]:
        w("capture LOSSY: %d frames missing (gaps in %d message sequences) -- missing from this capture, "
          "not errors on the bus; the receivers' own counters tell whether they got them\n"
          % (r["missing_frames"], r["counter_gaps"]))
    w("%-16s %5s %9s %9s %5s %5s %5s %5s %5s %5s\n" % ("message", "id", "frames", "rate Hz", "crc", "mac", "stale",
                                                     "miss", "rep", "len"))
    for m in r["messages"]:
        w("%-16s 0x%03X %9d %9.2f %5d %5d %5d %5d %5d %5d\n" % (
            m["name"], m["id"], m["frames"], m["rate_hz"], m["crc_errors"], m["bad_mac"], m["stale"], m["missing"],
            m["repeated"], m["bad_length"] + m["wrong_format"]))
    unk = r["unknown_ids"]
    w("unknown ids: %s\n" % (", ".join("%s (%d)" % kv for kv in sorted(unk.items())) if unk else "none"))
    w("errors: %d (crc %d, mac %d, stale %d, repeated %d, wrong length %d, wrong format %d, decode %d, unknown %d, "
      "error frames %d)\n" % (r["errors"], r["crc_errors"], r["bad_mac"], r["stale"], r["repeated"], r["bad_length"],
                              r["wrong_format"], r["decode_errors"], sum(unk.values()), r["error_frames"]))


def print_budget(db):
    b = dbc_budget(db)
    print("plain bus, classic CAN at %d bit/s: %.1f %% worst case (stuffing), %.1f %% nominal; worst tick %d bits "
          "= %.1f %%; %d frames, %d bytes per tick"
          % (b["bitrate"], b["load_worst_pct"], b["load_nominal_pct"], b["worst_tick_bits"], b["worst_tick_pct"],
             b["frames_per_tick"], b["bytes_per_tick"]))
    for rate in sorted({bitrate(db), 2000000, fd_bitrate(db), 5000000}):
        s = dbc_budget(db, secured=True, data_rate=rate)
        print("--bus-auth, CAN FD (%d-byte MAC), data phase at %d bit/s%s: %.1f %% worst case, %.1f %% nominal; "
              "worst tick %.0f us = %.1f %%; %d bytes per tick"
              % (mac_length(db), rate, " (no bit-rate switch)" if rate == bitrate(db) else "",
                 s["load_worst_pct"], s["load_nominal_pct"], s["worst_tick_us"], s["worst_tick_pct"],
                 s["bytes_per_tick"]))
    return b


def plot_signals(db, ins, signals, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(len(signals), 1, sharex=True, figsize=(9, 2.2 * len(signals)), squeeze=False)
    t0 = ins.t0 or 0.0
    for ax, s in zip(axes[:, 0], signals):
        ts, vs = ins.plot[s]
        msg, _, sig = s.partition(".")
        unit = db.get_message_by_name(msg).get_signal_by_name(sig).unit or ""
        ax.plot([t - t0 for t in ts], vs, lw=0.8)
        ax.set_ylabel("%s\n[%s]" % (s, unit), fontsize=8)
    axes[-1, 0].set_xlabel("time [s]")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print("plot: %s" % path)


def main(argv=None):
    try:
        return _main(argv)
    except BrokenPipeError:  # e.g. piped into head
        return 0


def _main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m hyqtools.can_inspect", description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("log", nargs="?", help="a CAN log (candump .log, .asc, .blf, ...)")
    ap.add_argument("--iface", help="inspect live traffic on this SocketCAN interface")
    ap.add_argument("--seconds", type=float, default=10.0, help="live: how long to listen (default 10)")
    ap.add_argument("--capture", help="live: keep the candump capture here (default: a temporary file)")
    ap.add_argument("--bus-auth", metavar="KEYFILE", help="the bus key: check every frame's MAC")
    ap.add_argument("--dbc", default=DBC)
    ap.add_argument("--plot", nargs="+", metavar="MSG.SIGNAL", default=[], help="plot these signals over time")
    ap.add_argument("--plot-out", default="can_signals.png", help="figure file for --plot")
    ap.add_argument("--json", help="also write the report as JSON here")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 if any frame is in error (a lossy capture is not an error; see --max-missing)")
    ap.add_argument("--max-missing", type=int, default=None, metavar="N",
                    help="with --check: also exit 1 if more than N frames are missing from the capture")
    ap.add_argument("--budget", action="store_true", help="print the bus-load budget of the DBC schedule")
    a = ap.parse_args(argv)
    if bool(a.log) == bool(a.iface) and not a.budget:
        sys.stderr.write("can_inspect: give a log file or --iface (not both)\n")
        return 2
    dropped, path = None, a.log
    if a.iface:                                   # record first: loading the DBC takes seconds in the VM
        path = a.capture or tempfile.NamedTemporaryFile(suffix=".log", delete=False).name
        sys.stderr.write("can_inspect: recording %s for %.1f s (Ctrl-C ends it early)\n" % (a.iface, a.seconds))
        try:
            dropped = capture_live(a.iface, a.seconds, path)
        except OSError as e:
            if not a.capture:
                os.unlink(path)
            sys.stderr.write("can_inspect: --iface %s: %s\n" % (a.iface, str(e).replace("\n", " ")))
            return 2
    try:
        db = load_db(a.dbc)
    except Exception as e:
        sys.stderr.write("can_inspect: cannot read %s: %s\n" % (a.dbc, e))
        return 2
    if a.budget:
        b = print_budget(db)
        if a.json:
            with open(a.json, "w") as f:
                json.dump({"plain": b, "secured": dbc_budget(db, secured=True)}, f, indent=1)
        return 0
    for s in a.plot:
        msg, dot, sig = s.partition(".")
        try:
            m = db.get_message_by_name(msg)
            m.get_signal_by_name(sig)
        except Exception:
            sys.stderr.write("can_inspect: --plot %s: no such MESSAGE.SIGNAL in the DBC\n" % s)
            return 2
    key = None
    if a.bus_auth:
        try:
            key = read_key(a.bus_auth)
        except (OSError, ValueError) as e:
            sys.stderr.write("can_inspect: --bus-auth=%s: %s\n" % (a.bus_auth, e))
            return 2
    ins = Inspector(db, a.plot, key=key)
    try:
        try:
            for fr in in_time_order(read_log(path, fd=True)):
                ins.feed(*fr)
        finally:
            if a.iface and not a.capture:
                os.unlink(path)
    except (OSError, ValueError) as e:
        sys.stderr.write("can_inspect: %s: %s\n" % (a.log or a.iface, str(e).replace("\n", " ")))
        return 2
    r = ins.report()
    if a.iface:
        r["capture_dropped"] = dropped            # None: not known (python-can)
        r["capture_kept_up"] = dropped == 0
    print_report(r)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(r, f, indent=1)
    if a.plot:
        plot_signals(db, ins, a.plot, a.plot_out)
    if a.check and (r["errors"] or r["frames"] == 0 or
                    (a.max_missing is not None and r["missing_frames"] > a.max_missing)):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
