#!/usr/bin/env python3
"""Cuts a short sequence of one tick kind out of a recorded one (for the cycle model).

usage: short_seq.py SRC DST train|predict TICKS [OFFSET]
Keeps sensor records from OFFSET on and rewrites the header's schedule:
train: TICKS training ticks.  predict: PREDICT_LEAD_IN training ticks (so the
scalers and readout are fitted, as in a real test phase), then TICKS prediction
ticks (network driving, no learning); cycle_model.py --skip leaves the lead-in
out.  Warm-up 0, no delay disturbance.  The target-mode run uses the predict
file with the image's "target" argument.
"""
import struct
import sys

HEADER = struct.Struct("<16I")   # replay_seq_header_t
TICK_BYTES = 204                 # replay_seq_tick_t
PREDICT_LEAD_IN = 40


def main():
    src, dst, kind, n = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
    off = int(sys.argv[5]) if len(sys.argv) > 5 else 500
    data = open(src, "rb").read()
    h = list(HEADER.unpack_from(data, 0))
    lead = 0 if kind == "train" else PREDICT_LEAD_IN
    if off + lead + n > h[1]:
        raise SystemExit(f"{src}: only {h[1]} ticks")
    # magic n_ticks mode stance train closing test warmup delay_start delay_len delay_ticks ...
    h[5], h[7] = 0, 0
    h[4], h[6] = (n, 0) if kind == "train" else (lead, n)
    n += lead
    h[1] = n
    h[10] = 0   # no delay disturbance
    body = data[HEADER.size + off * TICK_BYTES:HEADER.size + (off + n) * TICK_BYTES]
    with open(dst, "wb") as f:
        f.write(HEADER.pack(*h) + body)


if __name__ == "__main__":
    main()
