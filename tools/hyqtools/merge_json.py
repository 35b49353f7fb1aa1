#!/usr/bin/env python3
"""Merge several JSON objects (files) into one: merge_json.py OUT IN..."""
import json
import sys

if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
    print(__doc__)
    sys.exit(0 if len(sys.argv) > 1 else 2)
merged = {}
for path in sys.argv[2:]:
    with open(path) as f:
        merged.update(json.load(f))
with open(sys.argv[1], "w") as f:
    json.dump(merged, f, indent=2, sort_keys=True)
    f.write("\n")
print(json.dumps(merged, indent=2, sort_keys=True))
