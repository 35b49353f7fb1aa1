#!/usr/bin/env python3
"""Instructions per firmware tick on this host, per tick kind (make bench).

Runs build/bench_bin/bench_ctrl --only=KIND under callgrind with collection
switched on only inside the tick's function (hyq_ctrl_step, or elm_step for
the network's own step), and divides by the number of ticks.  Repeatable
where wall time is not (a shared machine).  valgrind 3.19 emulates no
AVX-512, so under it the firmware runs its AVX2 paths: the counts are those
of the AVX2 build of the same code.  Prints one JSON object.

usage: ctrl_icount.py BENCH_CTRL [TICKS]
"""
import json
import re
import shutil
import subprocess
import sys
import tempfile

KINDS = {"ctrl-train": "hyq_ctrl_step", "ctrl-predict": "hyq_ctrl_step", "ctrl-target": "hyq_ctrl_step",
         "elm-train": "elm_step", "elm-predict": "elm_step"}


def collected(bench, kind, fn, ticks):
    with tempfile.NamedTemporaryFile(suffix=".cg") as out:
        r = subprocess.run(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out.name}",
                            f"--toggle-collect={fn}", "--collect-atstart=no",
                            bench, f"--only={kind}", f"--ticks={ticks}"],
                           capture_output=True, text=True, check=True)
    m = re.search(r"Collected\s*:\s*(\d+)", r.stderr)
    if not m:
        raise SystemExit(f"ctrl_icount: no instruction count for {kind}:\n{r.stderr[-2000:]}")
    return int(m.group(1))


def count(bench, kind, fn, ticks):
    """The warm-up runs the same function: the difference of two runs is the ticks' own."""
    return (collected(bench, kind, fn, ticks) - collected(bench, kind, fn, 0)) / ticks


def main():
    bench = sys.argv[1]
    ticks = int(sys.argv[2]) if len(sys.argv) > 2 else 500
    if not shutil.which("valgrind"):
        print(json.dumps({"ctrl_icount_note": "valgrind not installed: no instruction counts"}))
        return
    out = {"ctrl_icount_method": f"callgrind, {ticks} ticks per kind after the warm-up, instructions inside "
                                 "the tick function, minus a run without them, / ticks; valgrind has no AVX-512, so these are the AVX2 paths"}
    for kind, fn in KINDS.items():
        out[f"icount_{kind.replace('-', '_')}_per_tick"] = round(count(bench, kind, fn, ticks))
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
