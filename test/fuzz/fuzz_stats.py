"""Collects libFuzzer's final stats (build/fuzz/<target>.log) into one JSON object."""
import json
import os
import re
import sys

out = {}
fuzz_dir, targets = sys.argv[1], sys.argv[2:]
for t in targets:
    text = open(os.path.join(fuzz_dir, t + ".log"), errors="replace").read()
    stat = dict(re.findall(r"stat::(\w+):\s+(\d+)", text))
    # libFuzzer's last status line ("#N DONE cov: C ft: F ..."): edges and features reached
    done = re.findall(r"#\d+\s+DONE\s+cov: (\d+) ft: (\d+)", text)
    out[t] = {
        "executions": int(stat.get("number_of_executed_units", 0)),
        "seconds": int(stat.get("total_time", 0) or 0),
        "peak_rss_mb": int(stat.get("peak_rss_mb", 0)),
        "coverage_edges": int(done[-1][0]) if done else None,
        "features": int(done[-1][1]) if done else None,
        "corpus_files": len(os.listdir(os.path.join(fuzz_dir, "corpus", t)))
        if os.path.isdir(os.path.join(fuzz_dir, "corpus", t)) else 0,
        "crashes": len([f for f in os.listdir(os.path.join(fuzz_dir, "artifacts")) if f.startswith(t + "-")]),
    }
print(json.dumps(out, indent=2, sort_keys=True))
