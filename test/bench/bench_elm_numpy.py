#!/usr/bin/env python3
"""bench_elm_numpy.py C_JSON - time a straightforward numpy float64 ELM
(forward: tanh(b + W_in x), W_out^T h; RLS: the textbook dense-P update) at
M = N = 80 with the same batch/median method as bench_elm.cpp, merge the
figures into the C/Eigen ones read from C_JSON and print one JSON object."""
import json
import sys
import time

import numpy as np

BATCH, REPS = 50, 301
N, FAN_IN, NOUT = 80, 320, 16


def median_ns(fn):
    t = []
    for r in range(REPS):
        t0 = time.perf_counter_ns()
        for b in range(BATCH):
            fn(r * BATCH + b)
        t.append((time.perf_counter_ns() - t0) / BATCH)
    return float(np.median(t))


def main():
    if len(sys.argv) != 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) == 2 else 2)
    with open(sys.argv[1]) as f:
        out = json.load(f)
    rng = np.random.default_rng(12)
    a = np.sqrt(3.0 / FAN_IN) / 1.5
    w_in = rng.uniform(-a, a, (N, FAN_IN))
    b = np.zeros(N)
    w_out = rng.uniform(-0.1, 0.1, (N, NOUT))
    xs = rng.uniform(-1.5, 1.5, (1024, FAN_IN))
    hs = np.tanh(xs @ w_in.T)
    ys = rng.uniform(-1.0, 1.0, (1024, NOUT))
    state = {"P": np.eye(N), "W": w_out.copy()}

    def forward(i):
        h = np.tanh(b + w_in @ xs[i % 1024])
        return w_out.T @ h

    def rls(i):
        h, y = hs[i % 1024], ys[i % 1024]
        P, W = state["P"], state["W"]
        ph = P @ h
        den = 1.0 + h @ ph
        e = W.T @ h - y
        P -= np.outer(ph, ph) / den
        W -= np.outer(ph / den, e)

    out["elm_numpy_forward_ns"] = round(median_ns(forward), 1)
    out["elm_numpy_rls_update_ns"] = round(median_ns(rls), 1)
    print(json.dumps(out, indent=2, sort_keys=True))


if __name__ == "__main__":
    main()
