#!/usr/bin/env python3
"""Seed corpus of fuzz_can_secure: 8-byte records (test/fuzz/fuzz_can_secure.c)
-- a key-and-message prefix for the differential check, then ticks, genuine
frames (delivered, repeated, altered), replays and raw frames.

  test/fuzz/can_secure_seeds.py OUTDIR
"""
import random
import sys
from pathlib import Path


def rec(op, *b):
    return bytes([op] + list(b) + [0] * (7 - len(b)))


def main(argv):
    if len(argv) != 1:
        sys.stderr.write(__doc__)
        return 2
    out = Path(argv[0])
    out.mkdir(parents=True, exist_ok=True)
    key = bytes(range(16))
    rnd = random.Random(13)
    seeds = {
        "deliver_all.bin": key + b"".join(rec(1, i) for i in range(12)) + rec(0, 1) + b"".join(rec(1, i) for i in range(12)),
        "repeat_and_replay.bin": key + rec(1, 0) + rec(1, 0) + rec(0, 2) + rec(2, 0, 1) + rec(1, 0) + rec(2, 3, 2),
        "altered.bin": key + b"".join(rec(1, i % 12, 0, i, 1 << (i % 8)) for i in range(24)) + rec(1, 5, 0, 9, 0, 1, 8),
        "raw.bin": key + b"".join(rec(3, i, 3, 16, i, 7, 9, 11) for i in range(20)),
        "mixed.bin": bytes(rnd.randrange(256) for _ in range(16 + 8 * 64)),
    }
    for name, data in seeds.items():
        (out / name).write_bytes(data)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
