"""The receivers' checks of a stream of frames (docs/can_protocol.md): format against the DBC,
E2E CRC over the tick it names, MAC (with a key: under the session key the capture's handshake
gives, hyqtools.can.session), freshness and sequence, each session on its own; frames missing
from a capture counted as capture loss, not bus errors; the bus load measured with exact
stuffing."""
import collections

from hyqtools.can import session as can_session
from hyqtools.can import wire as can_wire
from hyqtools.can.auth import TICK_BITS, frame_mac
from hyqtools.can.dbc import bitrate, data_id, fd_bitrate, mac_length, secured_length
from hyqtools.can.e2e import TICK_MASK, Freshness, e2e_crc, get_bits
from hyqtools.lib.firmware_params import TICK_HZ

LATE_TICKS = 1             # a frame may be captured this many ticks behind the bus's clock
MAX_TICK_GAP = 15000      # hal/can/hyq_can_map.h HYQ_CAN_MAX_TICK_GAP: the longest catch-up
FORM_WINDOW = 64          # without a key, the bus's form is the majority of its first DBC frames
MAX_PENDING = 100000      # frames held for the next SYNC: beyond, no SYNC is coming (they are corrupt)
FULL_MASK = (1 << TICK_BITS) - 1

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
        self.key = key                              # the bus key (the key file), or None: MACs not checked
        self.sessions = can_session.Sessions(key, self.mac_len)
        self.session_rows = []                      # per session: its nonces, and the error totals at its start
        self.offer = None                           # (frame, error totals) where the latest nonce was offered
        self.rate, self.fd_rate = bitrate(db), fd_bitrate(db)
        self.ticks_before = 0                       # the ticks the sessions before this one spanned
        self._new_clock()
        self.count = collections.Counter()
        self.first, self.last = {}, {}
        self.err = {k: collections.Counter() for k in (
            "crc_errors", "bad_mac", "stale", "replayed", "repeated", "bad_length", "wrong_format",
            "decode_errors")}
        self.gaps = collections.Counter()           # a message's ticks (counters) jumped: frames missing
        self.missing = collections.Counter()        # how many
        self.unknown = collections.Counter()
        self.forms = collections.Counter()          # plain / secured frames of DBC messages
        self.formats = collections.Counter()        # classic / fd / fd_brs, every frame
        self.error_frames = 0
        self.pending = []                           # CRC not matched near the clock: wait for the next SYNC
        self.after_gap = collections.Counter()      # ... and matched from it: frames after a capture gap
        self.session_keyed = False
        self.mode = "secured" if key else None      # plain or secured: the key, or the first frames' majority
        self.undecided = []                         # DBC frames held until the majority decides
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
        self.session_keyed |= m.name in can_session.MESSAGES
        self.count[m.name] += 1
        self.first.setdefault(m.name, t)
        self.last[m.name] = t
        form = self._form(m, data, fd)
        if form is None:
            self.err["bad_length"][m.name] += 1
            return
        self.forms[form] += 1
        if self.mode is None:
            self._hold(t, m, arb_id, data, form)
        else:
            self._judge(t, m, arb_id, data, form)

    def _hold(self, *frame):
        """Without a key the bus's form (plain or secured) is that of the majority
        of its first FORM_WINDOW DBC frames: each frame is then judged against it,
        so one frame of the other form cannot condemn the capture."""
        self.undecided.append(frame)
        if len(self.undecided) >= FORM_WINDOW:
            self._decide()

    def _decide(self):
        held, self.undecided = self.undecided, []
        if not held:
            return
        secured = sum(1 for f in held if f[-1] == "secured")
        self.mode = "secured" if 2 * secured > len(held) else "plain"
        for frame in held:
            self._judge(*frame)

    def _judge(self, t, m, arb_id, data, form):
        """The frame's form is the bus's: then its contents are checked."""
        if form != self.mode:
            self.err["wrong_format"][m.name] += 1   # classic where the bus is authenticated, or FD where not
            return
        self._check(t, m, arb_id, data)

    def _new_clock(self):
        """A session's clock and sequences start anew (a new trial starts at tick 0)."""
        self.tick = 0                               # the bus's clock: the newest tick a valid frame named
        self.clock = 0                              # ... in full, 32 bits (the MAC covers them)
        self.sync_tick = 0                          # the last SYNC's tick
        self.named_tick = None                      # the last tick a SYNC's CRC named (its MAC good or not)
        self.tick_first = self.tick_last = None     # the SYNC ticks the session spans
        self.syncs_seen = 0
        self.last_counter, self.last_tick, self.newest = {}, {}, {}   # per message: its newest tick

    def _full(self, tick):
        """The full 32-bit tick nearest the clock with these 24 low bits (what the MAC covers); never
        before tick 0 (a capture from the middle of a trial longer than 2**24 ticks, 18.6 h, is read
        as if it started in the first 2**24)."""
        d = (tick - self.clock) & TICK_MASK
        behind = d > TICK_MASK // 2 and self.clock + d > TICK_MASK
        return (self.clock + d - (TICK_MASK + 1 if behind else 0)) & FULL_MASK

    def _check(self, t, m, arb_id, data):
        """CRC over the tick it names, MAC, freshness, sequence; then the plotted signals."""
        name, payload = m.name, data[:m.length]
        if name in can_session.MESSAGES:
            self._check_handshake(m, arb_id, data)
            return
        fr = self.fresh[arb_id]
        tick = self._crc_tick(arb_id, payload, self.tick)
        if tick is None:
            # No tick near the bus's clock matches: a corrupt frame, or the capture
            # lost the SYNCs before it (candump's socket overflowed). The next SYNC
            # names the tick in full and decides (_resolve_pending).
            self.pending.append((name, arb_id, data))
            if len(self.pending) > MAX_PENDING:
                for held, _a, _d in self.pending:
                    self.err["crc_errors"][held] += 1
                self.pending = []
            return
        if name == "SYNC":
            self.named_tick = tick
        if not self._mac_ok(m, arb_id, data, tick):
            # a frame the key did not sign: a forgery, or the wrong key.  A SYNC
            # still names its tick in full: the frames held since the clock was
            # lost are judged by it (else a wrong key would read as CRC errors)
            self.err["bad_mac"][name] += 1
            if name == "SYNC":
                self._resolve_pending(tick)
            return
        if not self._fresh(name, tick):
            self.err["stale"][name] += 1
            return
        if self._sequence(name, fr, payload, tick) and name in self.plot_msgs:
            self._plot(t, m, payload)

    def _crc_tick(self, arb_id, payload, clock):
        """The tick near `clock` whose E2E CRC the payload carries, or None."""
        return next((k for k in self.fresh[arb_id].candidates(payload, clock)
                     if e2e_crc(payload, self.ids[arb_id], k) == payload[0]), None)

    def _mac_ok(self, m, arb_id, data, tick):
        key = self.sessions.frame_key()
        if not key:
            return True
        n = m.length
        return frame_mac(key, arb_id, data[:n], self._full(tick), self.mac_len) == data[n:n + self.mac_len]

    def _check_handshake(self, m, arb_id, data):
        """A SESSION_* frame: its CRC and MAC over the receiver's tick (0 before a trial's first SYNC),
        its freshness by its nonce (hyqtools.can.session); an authentic answer to a new nonce begins a
        session: the clock and sequences start anew, the frames after it are that session's."""
        name, payload = m.name, data[:m.length]
        tick = next((k for k in dict.fromkeys((0, self.clock))
                     if e2e_crc(payload, self.ids[arb_id], k & TICK_MASK) == payload[0]), None)
        if tick is None:
            self.err["crc_errors"][name] += 1
            return
        sig = m.get_signal_by_name("Nonce")
        nonce = get_bits(payload, sig.start, sig.length).to_bytes(sig.length // 8, "big")
        offered = self.sessions.offered
        verdict = self.sessions.judge(name, arb_id, payload, data[m.length:m.length + self.mac_len], tick, nonce)
        if self.sessions.offered != offered:        # a new controller's nonce: its session starts here
            self.offer = (self.frames - 1, self._error_totals())
        if verdict == can_session.NEW:
            self._begin_session(nonce)
        elif verdict != can_session.OK:
            self.err[verdict][name] += 1

    def _begin_session(self, nn):
        if self.pending and self.named_tick is not None:
            self._resolve_pending(self.named_tick)  # the last session's frames after its last SYNC
        if self.tick_first is not None:
            self.ticks_before += (self.tick_last - self.tick_first + 1) & TICK_MASK
        nc = self.sessions.begin()[0]
        self._new_clock()
        at, before = self.offer if nc is not None else (self.frames - 1, self._error_totals())
        self.session_rows.append({"nonce_ctrl": nc.hex() if nc else None, "nonce_nodes": nn.hex(),
                                  "at_frame": at, "errors_before": before})

    def _error_totals(self):
        tot = {k: sum(c.values()) for k, c in self.err.items()}
        tot["unknown"] = sum(self.unknown.values())
        return tot

    def _plot(self, t, m, payload):
        try:
            vals = m.decode(bytes(payload), decode_choices=False)
        except Exception:
            self.err["decode_errors"][m.name] += 1
            return
        for sig, key in self.plot_msgs[m.name]:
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
        self.clock = self._full(tick)
        self.tick_first = tick if self.tick_first is None else self.tick_first
        self.tick_last = tick
        return True

    def _resolve_pending(self, sync_tick):
        """Frames held since the clock was lost: those whose CRC matches a tick
        up to this SYNC's belong to ticks whose SYNC the capture missed
        (capture loss) -- if their MAC holds; the others are corrupt."""
        for name, arb_id, data in self.pending:
            tick = self._crc_tick(arb_id, data[:self.by_id[arb_id].length], sync_tick)
            if tick is None:
                self.err["crc_errors"][name] += 1
            elif not self._mac_ok(self.by_id[arb_id], arb_id, data, tick):
                self.err["bad_mac"][name] += 1
            else:
                self.after_gap[name] += 1
        self.pending = []

    def _sequence(self, name, fr, payload, tick):
        """A frame's place in its message's sequence: False for a replay (a tick
        before the message's newest: not a gap of 2**24 ticks) or a repeat; a
        jump ahead counts the frames missing between."""
        newest = self.newest.get(name)
        if newest is not None and 0 < (newest - tick) & TICK_MASK <= TICK_MASK // 2:
            self.err["replayed"][name] += 1
            return False
        self.newest[name] = tick
        if fr.tick_counter:
            prev, self.last_tick[name] = self.last_tick.get(name), tick
            d = None if prev is None else (tick - prev) & TICK_MASK
        else:
            c = payload[1] & 0x0F
            prev, self.last_counter[name] = self.last_counter.get(name), c
            d = None if prev is None else (c - prev) & 0x0F
        if d == 0:
            self.err["repeated"][name] += 1
            return False
        if d is not None and d != 1:
            self.gaps[name] += 1
            self.missing[name] += d - 1
        return True

    def _session_report(self, totals):
        """Each session the capture holds: its nonces, its frames (from the first frame after the
        session before, the first session from the capture's start) and the errors among them."""
        rows, ends = [], [r["at_frame"] for r in self.session_rows[1:]] + [self.frames]
        end_totals = [r["errors_before"] for r in self.session_rows[1:]] + [dict(totals, unknown=sum(
            self.unknown.values()))]
        start = 0
        for r, end, after in zip(self.session_rows, ends, end_totals):
            errs = {k: after[k] - r["errors_before"][k] for k in after} if rows else dict(after)
            rows.append({"nonce_ctrl": r["nonce_ctrl"], "nonce_nodes": r["nonce_nodes"],
                         "key_derived": bool(self.key), "frames": end - start,
                         "errors": sum(errs.values()), "bad_mac": errs["bad_mac"], "replayed": errs["replayed"]})
            start = end
        return rows

    def report(self):
        self._decide()                              # a capture shorter than the window
        if self.pending and self.named_tick is not None:
            self._resolve_pending(self.named_tick)  # the frames after the last SYNC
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
        ticks = self.ticks_before + ((self.tick_last - self.tick_first + 1) & TICK_MASK
                                     if self.tick_first is not None else 0)
        span_s = ticks / TICK_HZ                    # lock-step: the bus time the captured ticks stand for
        r = {
            "frames": self.frames, "duration_s": dur, "bitrate": self.rate, "data_bitrate": self.fd_rate,
            "mode": self.mode or "none", "mac_checked": bool(self.key), "session_keyed": self.session_keyed,
            "sessions": self._session_report(tot),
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
        r["errors_sequence"] = r["counter_gaps"] + tot["repeated"] + tot["replayed"]
        r["after_capture_gap"] = sum(self.after_gap.values())
        return r
