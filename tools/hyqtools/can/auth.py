"""Authenticated frames (--bus-auth, hal/can/can_auth.h): the key file, AES-CMAC (cryptography's),
the truncated MAC over id, payload and the full 32-bit freshness value, and the session key both
ends derive from the start-up handshake's nonces (docs/can_protocol.md, "The session")."""

import os
import stat

TICK_BITS = 32             # the MAC covers the whole tick (the CRC only its low 24 bits: e2e.py)
SESSION_LABEL = b"HyQ session"


KEY_FILE_MAX = 80   # more than a key file of either format holds (hal/can/can_auth.c)


def read_key(path):
    """A --bus-auth key file, by hal/can/can_auth.c's rules (docs/can_protocol.md): the name says
    the format, KEY.hex (32 hexadecimal digits, one newline allowed) or KEY.bin (16 raw bytes),
    never guessed; a regular file of this user's (or root's), closed to group and others, as ssh
    wants; not all zeros.  ValueError with the reason otherwise."""
    path = os.fspath(path)
    suffix = os.path.splitext(path)[1]
    if suffix not in (".hex", ".bin"):
        raise ValueError("name the key file KEY.hex (32 hexadecimal digits) or KEY.bin (16 raw bytes): "
                         "its format is never guessed")
    try:
        f = open(path, "rb")
    except OSError as e:
        raise ValueError("cannot read the key file: %s" % e.strerror)
    with f:
        st = os.fstat(f.fileno())
        if not stat.S_ISREG(st.st_mode):
            raise ValueError("not a regular file")
        if st.st_uid not in (os.geteuid(), 0):
            raise ValueError("the key file belongs to another user (uid %d)" % st.st_uid)
        if st.st_mode & (stat.S_IRWXG | stat.S_IRWXO):
            raise ValueError("permissions %04o are too open: the key must not be accessible by group or "
                             "others (chmod 600 %s)" % (stat.S_IMODE(st.st_mode), path))
        raw = f.read(KEY_FILE_MAX)
    hexform = suffix == ".hex"
    body = raw[:-2] if raw.endswith(b"\r\n") else raw[:-1] if hexform and raw.endswith(b"\n") else raw
    what = "32 hexadecimal digits" if hexform else "16 raw bytes"
    if len(body) != (32 if hexform else 16):
        raise ValueError("expected a 128-bit key, %s; the file has %s%d bytes"
                         % (what, "at least " if len(raw) >= KEY_FILE_MAX else "", len(raw)))
    try:
        key = bytes.fromhex(body.decode("ascii")) if hexform else body
    except (UnicodeDecodeError, ValueError):
        raise ValueError("expected a 128-bit key, %s; found other characters" % what)
    if hexform and len(key) != 16:   # fromhex skips white space
        raise ValueError("expected a 128-bit key, %s; found other characters" % what)
    if not any(key):
        raise ValueError("the key is all zeros (make one: openssl rand -hex 16 > KEY.hex)")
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
