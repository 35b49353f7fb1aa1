#!/usr/bin/env python3
"""Adds callgrind's instruction counts per frame to build/bench/can_frame.json:
bench_can_frame run once per variant under callgrind (DIR/cg.VARIANT.out);
the plain run's count is subtracted from the others' for the MAC alone (the
start-up -- OpenSSL's init included -- stays in both: a few % at 2000 ticks).
Usage: bench_can_callgrind.py DIR TICKS JSON"""
import json
import re
import sys

FRAMES = 17


def total_ir(path):
    for line in open(path):
        m = re.match(r"(?:summary|totals):\s+(\d+)", line)
        if m:
            return int(m.group(1))
    raise SystemExit("no total in %s" % path)


def main():
    d, ticks, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    res = json.load(open(out))
    ir = {v: total_ir("%s/cg.%s.out" % (d, v)) for v in ("plain", "openssl", "firmware")}
    row = res["can_frame_host"]
    for v, n in ir.items():
        row["insns_per_frame_%s" % v] = round(n / (ticks * FRAMES))
    row["insns_method"] = "callgrind Ir of the whole run / (%d ticks x %d frames), start-up included" % (ticks, FRAMES)
    json.dump(res, open(out, "w"), indent=1)


if __name__ == "__main__":
    main()
