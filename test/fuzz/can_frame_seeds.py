#!/usr/bin/env python3
"""Seed corpus of fuzz_can_frame from real frames: a candump -L log of a vbus
trial (./hyq_ctrl --hal=vbus:log=PATH) cut into the target's 13-byte records
(4 bytes id little-endian, 1 byte length, 8 data bytes).

  test/fuzz/can_frame_seeds.py LOG OUTDIR [--ticks N]
"""
import struct
import sys
from pathlib import Path


def records(log):
    for line in Path(log).read_text().splitlines():
        parts = line.split()
        if len(parts) != 3 or "#" not in parts[2]:
            continue
        ident, data = parts[2].split("#", 1)
        raw = bytes.fromhex(data)
        yield struct.pack("<IB", int(ident, 16), len(raw)) + raw.ljust(8, b"\0")


def main(argv):
    if len(argv) < 2:
        sys.stderr.write(__doc__)
        return 2
    ticks = int(argv[argv.index("--ticks") + 1]) if "--ticks" in argv else 3
    recs = list(records(argv[0]))
    out = Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    sync = [i for i, r in enumerate(recs) if r[:4] == struct.pack("<I", 1)]
    # the start (ARM, heartbeats, first ticks), one tick in the middle, the end (SHUTDOWN)
    pieces = {"start.bin": recs[: sync[ticks]] if len(sync) > ticks else recs,
              "mid_tick.bin": recs[sync[len(sync) // 2]: sync[len(sync) // 2 + 1]] if len(sync) > 2 else [],
              "end.bin": recs[sync[-1]:] if sync else []}
    for name, rs in pieces.items():
        (out / name).write_bytes(b"".join(rs))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
