"""The sessions of an authenticated bus as a capture's reader follows them (docs/can_protocol.md,
"The session"): SESSION_CTRL brings the controller's nonce Nc, sealed with the bus key; SESSION_NODES
the nodes' Nn, sealed with the session key K_s the two nonces give (auth.session_key).  From an
authentic answer on, every other frame is checked with K_s; before any, with the bus key (what
either end seals with before its session stands, hyq_can_map.c mac_key).  A handshake frame's
freshness is its nonce: a SESSION_CTRL whose nonce an earlier session used is a replay, however
valid its MAC; an old SESSION_NODES fails its MAC under the new Nc."""
from hyqtools.can.auth import frame_mac, session_key

CTRL, NODES = "SESSION_CTRL", "SESSION_NODES"
MESSAGES = (CTRL, NODES)
OK, NEW, BAD_MAC, REPLAYED, REPEATED = "ok", "new session", "bad_mac", "replayed", "repeated"


class Sessions:
    """The handshake frames judged in capture order; the key every other frame is checked with."""

    def __init__(self, bus_key, mac_len):
        self.bus_key, self.mac_len = bus_key, mac_len
        self.current = None        # the standing session: (Nc, Nn, K_s)
        self.offered = None        # Nc of the latest authentic SESSION_CTRL (this session's, or the next's)
        self.past = set()          # every earlier session's Nc
        self.last_counter = {}     # a handshake message's rolling counter in this session
        self.candidate = None      # the session an authentic answer just brought (begin() installs it)

    def frame_key(self):
        """The key of every frame but the handshake's: the session's once one stands, else the bus key."""
        return self.current[2] if self.current else self.bus_key

    def judge(self, name, arb_id, payload, mac, tick, nonce):
        """A handshake frame whose CRC held for `tick`: OK, NEW (an authentic answer to a new nonce:
        a session begins), BAD_MAC, REPLAYED or REPEATED."""
        if name == CTRL:
            if not self._signed(self.bus_key, arb_id, payload, mac, tick):
                return BAD_MAC
            if nonce in self.past:
                return REPLAYED
            if nonce != self.offered:
                self.last_counter.pop(CTRL, None)       # a new controller: its counter starts anew
            self.offered = nonce
            return self._in_sequence(name, payload)
        for nc in dict.fromkeys((self.offered, self.current and self.current[0])):
            key = session_key(self.bus_key, nc, nonce) if self.bus_key and nc is not None else None
            if self.bus_key and (key is None or not self._signed(key, arb_id, payload, mac, tick)):
                continue
            if self.current and (nc, nonce) == self.current[:2]:
                return self._in_sequence(name, payload)  # the same answer again, to a repeated SESSION_CTRL
            self.candidate = (nc, nonce, key, payload[1] & 0x0F)
            return NEW
        return BAD_MAC

    def begin(self):
        """The session judge() found (NEW) stands from now on (once the frames before it are judged)."""
        nc, nn, key, counter = self.candidate
        if self.current:
            self.past.add(self.current[0])
        self.current, self.offered = (nc, nn, key), nc
        self.last_counter = {CTRL: self.last_counter.get(CTRL), NODES: counter}
        return self.current

    def _signed(self, key, arb_id, payload, mac, tick):
        return key is None or frame_mac(key, arb_id, payload, tick, self.mac_len) == bytes(mac)

    def _in_sequence(self, name, payload):
        c = payload[1] & 0x0F
        if self.last_counter.get(name) == c:
            return REPEATED
        self.last_counter[name] = c
        return OK
