#!/usr/bin/env python3
"""can_inspect - traffic inspection of the HyQ bus with the DBC.

    .venv/bin/python -m hyqtools.can_inspect build/hil/candump.log            # a log: candump -l/-L .log, .asc, .blf, ...
    .venv/bin/python -m hyqtools.can_inspect --iface vcan0 --seconds 10       # live (python-can socketcan)
    .venv/bin/python -m hyqtools.can_inspect LOG --plot ENC_POS_LF.PosHFE LOADCELLS.GrfLF --plot-out f.png
    .venv/bin/python -m hyqtools.can_inspect LOG --check --json report.json   # exit 1 on any error
    .venv/bin/python -m hyqtools.can_inspect --budget                         # the DBC's bus-load budget

Decodes every frame with hal/can/hyq.dbc (cantools), checks the E2E CRC and
rolling counter of each message (docs/can_protocol.md), and prints per-message
rates, measured bus load, counter gaps, CRC errors, wrong lengths and unknown
ids.  Exit status: 0 ok, 1 errors found with --check, 2 bad input.
"""
import argparse
import collections
import json
import os
import sys

from hyqtools import firmware_params
from hyqtools.paths import DBC as _DBC_PATH

DBC = str(_DBC_PATH)
TICK_HZ = firmware_params.TICK_HZ

# ---------------------------------------------------------------- E2E (profile 2)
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


TICK_MASK = 0xFFFFFF


def fv_bytes(tick):
    """The freshness value in the CRC: the 24-bit tick, most significant byte first."""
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
    """How a message names its control tick (docs/can_protocol.md): its Tick
    signal (SYNC, ARM: the whole tick; heartbeats: its low byte) or its counter
    (the tick mod 16, messages sent once per tick)."""

    def __init__(self, msg, tick_ms):
        sig = next((s for s in msg.signals if s.name == "Tick"), None)
        self.start, self.bits = (sig.start, sig.length) if sig else (8, 4)
        self.tick_counter = (msg.cycle_time or 0) == tick_ms
        self.full = self.bits >= 24

    def candidates(self, data, tick):
        """The ticks this frame may belong to, seen from a bus whose clock is at
        `tick`: the one named in full, or the nearest ticks below and above
        with the named low bits (a capture may have missed SYNCs)."""
        low = get_bits(data, self.start, self.bits)
        if self.full:
            return [low & TICK_MASK]
        mod = 1 << self.bits
        below = (tick - ((tick - low) % mod)) & TICK_MASK
        return [below, (below + mod) & TICK_MASK]


# ---------------------------------------------------------------- bus load
def frame_bits(n_bytes, worst=True):
    """Bits on the wire of a classic CAN 2.0A data frame with n data bytes,
    including the 3-bit intermission.  Worst case adds the maximum number of
    stuff bits over the 34 + 8n stuffable bits: floor((34 + 8n - 1) / 4)."""
    nominal = 47 + 8 * n_bytes
    return nominal + ((34 + 8 * n_bytes - 1) // 4 if worst else 0)


def load_db(path=DBC):
    import cantools
    return cantools.database.load_file(path)


def data_id(msg):
    return msg.dbc.attributes["E2E_DataID"].value


def bitrate(db):
    return db.dbc.attributes["Baudrate"].value


def dbc_budget(db):
    """Bus load the DBC schedule needs: every message at its GenMsgCycleTime
    (event messages, cycle 0, excluded); also the worst single control tick
    (heartbeats are staggered: at most one per tick)."""
    rows, bits_s_worst, bits_s_nom = [], 0.0, 0.0
    tick_worst = 0
    hb_max = 0
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        cyc = m.cycle_time or 0
        hz = 1000.0 / cyc if cyc else 0.0
        w, n = frame_bits(m.length), frame_bits(m.length, worst=False)
        rows.append({"name": m.name, "id": m.frame_id, "dlc": m.length, "cycle_ms": cyc, "hz": hz,
                     "bits_nominal": n, "bits_worst": w})
        bits_s_worst += hz * w
        bits_s_nom += hz * n
        if cyc and cyc * TICK_HZ / 1000.0 <= 1.0:
            tick_worst += w
        elif cyc:
            hb_max = max(hb_max, w)
    rate = bitrate(db)
    return {
        "bitrate": rate,
        "load_worst_pct": 100.0 * bits_s_worst / rate,
        "load_nominal_pct": 100.0 * bits_s_nom / rate,
        "worst_tick_bits": tick_worst + hb_max,
        "worst_tick_pct": 100.0 * (tick_worst + hb_max) / (rate / TICK_HZ),
        "messages": rows,
    }


# ---------------------------------------------------------------- analysis
class Inspector:
    def __init__(self, db, plot_signals=()):
        self.db = db
        self.by_id = {m.frame_id: m for m in db.messages}
        self.ids = {m.frame_id: data_id(m) for m in db.messages}
        tick_ms = db.get_message_by_name("SYNC").cycle_time
        self.fresh = {m.frame_id: Freshness(m, tick_ms) for m in db.messages}
        self.tick = 0                               # the bus's clock: the last SYNC's tick
        self.count = collections.Counter()
        self.first, self.last = {}, {}
        self.last_counter = {}
        self.last_tick = {}
        self.stale = collections.Counter()
        self.crc_errors = collections.Counter()
        self.gaps = collections.Counter()          # counter jumps
        self.lost = collections.Counter()          # frames missing according to the counters
        self.repeats = collections.Counter()
        self.bad_length = collections.Counter()
        self.decode_errors = collections.Counter()
        self.unknown = collections.Counter()
        self.t0 = self.t1 = None
        self.bits_worst = self.bits_nominal = 0
        self.frames = 0
        self.capture_dropped = 0                   # candump -d's own count (set by the caller)
        self.plot = {s: ([], []) for s in plot_signals}
        self.plot_msgs = collections.defaultdict(list)
        for s in plot_signals:
            msg, _, sig = s.partition(".")
            self.plot_msgs[msg].append((sig, s))

    def feed(self, t, arb_id, data, extended=False, remote=False, error=False):
        if error:
            return
        self.frames += 1
        self.t0 = t if self.t0 is None else self.t0
        self.t1 = t
        n = len(data)
        self.bits_worst += frame_bits(n)
        self.bits_nominal += frame_bits(n, worst=False)
        m = None if (extended or remote) else self.by_id.get(arb_id)
        if m is None:
            self.unknown["%s0x%X" % ("x" if extended else "", arb_id)] += 1
            return
        name = m.name
        self.count[name] += 1
        self.first.setdefault(name, t)
        self.last[name] = t
        if n != m.length:
            self.bad_length[name] += 1
            return
        fr = self.fresh[arb_id]
        tick = next((k for k in fr.candidates(data, self.tick) if e2e_crc(data, self.ids[arb_id], k) == data[0]),
                    None)
        if tick is None:
            self.crc_errors[name] += 1
            return
        if name == "SYNC":
            ahead = (tick - self.tick) & TICK_MASK
            if self.count["SYNC"] > 1 and not 0 < ahead <= 15000:
                self.stale[name] += 1
                return
            self.tick = tick
        elif name == "ARM":
            pass                                    # the controller's tick when it sent it
        elif tick != self.tick:
            if (tick - self.tick) & TICK_MASK > TICK_MASK // 2:
                self.stale[name] += 1               # a frame of an earlier tick
                return
            self.tick = tick                        # the capture missed the SYNC of this tick
        if fr.tick_counter:
            prev = self.last_tick.get(name)
            d = None if prev is None else (tick - prev) & TICK_MASK
            self.last_tick[name] = tick
        else:
            c = data[1] & 0x0F
            prev = self.last_counter.get(name)
            d = None if prev is None else (c - prev) & 0x0F
            self.last_counter[name] = c
        if d == 0:
            self.repeats[name] += 1
        elif d is not None and d != 1:
            self.gaps[name] += 1
            self.lost[name] += d - 1
        if name in self.plot_msgs:
            try:
                vals = m.decode(bytes(data), decode_choices=False)
            except Exception:
                self.decode_errors[name] += 1
                return
            for sig, key in self.plot_msgs[name]:
                if sig in vals:
                    self.plot[key][0].append(t)
                    self.plot[key][1].append(vals[sig])

    def decode_all_check(self, frames):
        """Full decode of every frame with cantools (slower; --full)."""
        for arb_id, data in frames:
            m = self.by_id.get(arb_id)
            if m is not None and len(data) == m.length:
                try:
                    m.decode(bytes(data))
                except Exception:
                    self.decode_errors[m.name] += 1

    def report(self):
        dur = (self.t1 - self.t0) if self.frames > 1 else 0.0
        rate = bitrate(self.db)
        msgs = []
        for m in sorted(self.db.messages, key=lambda m: m.frame_id):
            n = self.count.get(m.name, 0)
            span = self.last.get(m.name, 0) - self.first.get(m.name, 0)
            msgs.append({"name": m.name, "id": m.frame_id, "frames": n,
                         "rate_hz": (n - 1) / span if n > 1 and span > 0 else 0.0,
                         "crc_errors": self.crc_errors[m.name], "stale": self.stale[m.name],
                         "counter_gaps": self.gaps[m.name],
                         "lost": self.lost[m.name], "repeated": self.repeats[m.name],
                         "bad_length": self.bad_length[m.name], "decode_errors": self.decode_errors[m.name]})
        errors = (sum(self.crc_errors.values()) + sum(self.stale.values()) + sum(self.gaps.values())
                  + sum(self.repeats.values())
                  + sum(self.bad_length.values()) + sum(self.decode_errors.values()) + sum(self.unknown.values()))
        syncs = self.count.get("SYNC", 0)
        tick_s = syncs / TICK_HZ  # lock-step: the bus time the trial stands for
        return {
            "frames": self.frames, "duration_s": dur, "bitrate": rate, "syncs": syncs,
            # lock-step logs run slower or faster than the wall clock: the load
            # at the nominal 250 Hz is what the robot's bus would carry.
            "bus_load_at_250hz_worst_pct": 100.0 * self.bits_worst / (rate * tick_s) if syncs else 0.0,
            "bus_load_at_250hz_nominal_pct": 100.0 * self.bits_nominal / (rate * tick_s) if syncs else 0.0,
            "bus_load_worst_pct": 100.0 * self.bits_worst / (rate * dur) if dur > 0 else 0.0,
            "bus_load_nominal_pct": 100.0 * self.bits_nominal / (rate * dur) if dur > 0 else 0.0,
            "crc_errors": sum(self.crc_errors.values()), "stale": sum(self.stale.values()),
            "counter_gaps": sum(self.gaps.values()),
            "lost": sum(self.lost.values()), "repeated": sum(self.repeats.values()),
            "bad_length": sum(self.bad_length.values()), "decode_errors": sum(self.decode_errors.values()),
            "unknown_ids": dict(self.unknown), "errors": errors,
            # corrupt frames are never capture loss; sequence errors (gaps, repeats)
            # may be, when the capturing socket dropped frames (capture_dropped)
            "errors_corrupt": (sum(self.crc_errors.values()) + sum(self.bad_length.values())
                               + sum(self.decode_errors.values()) + sum(self.unknown.values())),
            "errors_sequence": sum(self.gaps.values()) + sum(self.repeats.values()),
            "capture_dropped": self.capture_dropped, "messages": msgs,
        }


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
        import re
        kept, dropped = [], 0
        with open(path) as f:
            for line in f:
                if line.startswith("DROPCOUNT:"):
                    m = re.search(r"dropped (\d+) CAN frame", line)
                    dropped += int(m.group(1)) if m else 0
                else:
                    kept.append(line)
        if drops is not None:
            drops["capture_dropped"] = drops.get("capture_dropped", 0) + dropped
        reader = can.CanutilsLogReader(io.StringIO("".join(kept)))
    for msg in reader if reader is not None else can.LogReader(path):
        row = (msg.timestamp, msg.arbitration_id, bytes(msg.data), msg.is_extended_id,
               msg.is_remote_frame, msg.is_error_frame)
        yield row + (msg.is_fd, msg.bitrate_switch) if fd else row


def read_live(iface, seconds):
    import time
    import can
    with can.Bus(interface="socketcan", channel=iface) as bus:
        end = time.time() + seconds
        while time.time() < end:
            msg = bus.recv(timeout=0.1)
            if msg is not None:
                yield (msg.timestamp, msg.arbitration_id, bytes(msg.data), msg.is_extended_id,
                       msg.is_remote_frame, msg.is_error_frame)


def print_report(r, out=sys.stdout):
    w = out.write
    w("%d frames over %.3f s; bus load %.1f %% (worst-case stuffing), %.1f %% (no stuffing) of %d bit/s\n"
      % (r["frames"], r["duration_s"], r["bus_load_worst_pct"], r["bus_load_nominal_pct"], r["bitrate"]))
    if r["syncs"]:
        w("%d SYNC ticks: at the nominal 250 Hz the bus load is %.1f %% (worst-case stuffing), %.1f %% (no stuffing)\n"
          % (r["syncs"], r["bus_load_at_250hz_worst_pct"], r["bus_load_at_250hz_nominal_pct"]))
    w("%-16s %5s %9s %9s %5s %5s %5s %5s %5s\n" % ("message", "id", "frames", "rate Hz", "crc", "gaps", "lost",
                                                  "rep", "len"))
    for m in r["messages"]:
        w("%-16s 0x%03X %9d %9.2f %5d %5d %5d %5d %5d\n" % (m["name"], m["id"], m["frames"], m["rate_hz"],
                                                         m["crc_errors"], m["counter_gaps"], m["lost"],
                                                         m["repeated"], m["bad_length"]))
    unk = r["unknown_ids"]
    w("unknown ids: %s\n" % (", ".join("%s (%d)" % kv for kv in sorted(unk.items())) if unk else "none"))
    w("errors: %d (crc %d, counter gaps %d, repeated %d, wrong length %d, decode %d, unknown %d)\n"
      % (r["errors"], r["crc_errors"], r["counter_gaps"], r["repeated"], r["bad_length"], r["decode_errors"],
         sum(unk.values())))
    if r.get("capture_dropped"):
        w("the capture itself dropped %d frames (candump -d DROPCOUNT): counter gaps up to that are capture "
          "loss, not bus errors (the nodes' own counters decide: hyqtools.hil_check)\n" % r["capture_dropped"])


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
    ap.add_argument("--dbc", default=DBC)
    ap.add_argument("--plot", nargs="+", metavar="MSG.SIGNAL", default=[], help="plot these signals over time")
    ap.add_argument("--plot-out", default="can_signals.png", help="figure file for --plot")
    ap.add_argument("--json", help="also write the report as JSON here")
    ap.add_argument("--check", action="store_true", help="exit 1 if any frame is in error")
    ap.add_argument("--budget", action="store_true", help="print the bus-load budget of the DBC schedule")
    a = ap.parse_args(argv)
    try:
        db = load_db(a.dbc)
    except Exception as e:
        sys.stderr.write("can_inspect: cannot read %s: %s\n" % (a.dbc, e))
        return 2
    if a.budget:
        b = dbc_budget(db)
        print("DBC schedule at %d bit/s: %.1f %% worst case (stuffing), %.1f %% nominal; worst tick %d bits = %.1f %%"
              % (b["bitrate"], b["load_worst_pct"], b["load_nominal_pct"], b["worst_tick_bits"], b["worst_tick_pct"]))
        if a.json:
            with open(a.json, "w") as f:
                json.dump(b, f, indent=1)
        return 0
    if bool(a.log) == bool(a.iface):
        sys.stderr.write("can_inspect: give a log file or --iface (not both)\n")
        return 2
    for s in a.plot:
        msg, dot, sig = s.partition(".")
        try:
            m = db.get_message_by_name(msg)
            m.get_signal_by_name(sig)
        except Exception:
            sys.stderr.write("can_inspect: --plot %s: no such MESSAGE.SIGNAL in the DBC\n" % s)
            return 2
    ins = Inspector(db, a.plot)
    drops = {}
    try:
        src = read_log(a.log, drops) if a.log else read_live(a.iface, a.seconds)
        for fr in src:
            ins.feed(*fr)
        ins.capture_dropped = drops.get("capture_dropped", 0)
    except (OSError, ValueError) as e:
        sys.stderr.write("can_inspect: %s: %s\n" % (a.log or a.iface, e))
        return 2
    r = ins.report()
    print_report(r)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(r, f, indent=1)
    if a.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(len(a.plot), 1, sharex=True, figsize=(9, 2.2 * len(a.plot)), squeeze=False)
        t0 = ins.t0 or 0.0
        for ax, s in zip(axes[:, 0], a.plot):
            ts, vs = ins.plot[s]
            msg, _, sig = s.partition(".")
            unit = db.get_message_by_name(msg).get_signal_by_name(sig).unit or ""
            ax.plot([t - t0 for t in ts], vs, lw=0.8)
            ax.set_ylabel("%s\n[%s]" % (s, unit), fontsize=8)
        axes[-1, 0].set_xlabel("time [s]")
        fig.tight_layout()
        fig.savefig(a.plot_out, dpi=110)
        print("plot: %s" % a.plot_out)
    if a.check and (r["errors"] or r["frames"] == 0):
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
