"""Authenticated frames (--bus-auth, hal/can/can_auth.h): the key file, AES-CMAC (cryptography's),
the truncated MAC over id, payload and the full 32-bit freshness value, and the session key both
ends derive from the start-up handshake's nonces (docs/can_protocol.md, "The session")."""

TICK_BITS = 32             # the MAC covers the whole tick (the CRC only its low 24 bits: e2e.py)
SESSION_LABEL = b"HyQ session"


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


def cmac(key, msg):
    """AES-128-CMAC (NIST SP 800-38B) of msg under key: cryptography's, its key schedule kept per key."""
    if key not in _CMAC:
        from cryptography.hazmat.primitives.ciphers import algorithms
        from cryptography.hazmat.primitives.cmac import CMAC
        _CMAC[key] = CMAC(algorithms.AES(key))
    c = _CMAC[key].copy()
    c.update(bytes(msg))
    return c.finalize()


def frame_mac(key, arb_id, payload, tick, n):
    """The truncated MAC of an authenticated frame: AES-CMAC over the 11-bit id (2 bytes), the
    payload and the full 32-bit tick (4 bytes), most significant byte first (hyq_can_map.c)."""
    fv = (tick % (1 << TICK_BITS)).to_bytes(TICK_BITS // 8, "big")
    return cmac(key, arb_id.to_bytes(2, "big") + bytes(payload) + fv)[:n]


def session_key(bus_key, nc, nn):
    """K_s = AES-CMAC(K, 0x01 | "HyQ session" | 0x00 | Nc | Nn | 0x00 0x80): NIST SP 800-108's KDF in
    counter mode with CMAC as its PRF, one 128-bit block, as hyq_can_map.c derive_session_key builds it
    (the nonces 6 bytes each, most significant first)."""
    return cmac(bus_key, b"\x01" + SESSION_LABEL + b"\x00" + bytes(nc) + bytes(nn) + b"\x00\x80")
