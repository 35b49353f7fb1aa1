"""The fault registry is one list: firmware/fault_codes.h, docs/faults.md (and the DBC)."""
import re
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def header_codes():
    text = (REPO / "firmware" / "fault_codes.h").read_text()
    return {int(num): name for name, num in re.findall(r"X\((\w+),\s*(\d+),", text)}


def test_codes_are_unique_and_dense():
    codes = header_codes()
    assert sorted(codes) == list(range(len(codes)))
    assert codes[0] == "NONE"


def test_docs_table_matches_the_header():
    docs = (REPO / "docs" / "faults.md").read_text()
    rows = {int(n): name for n, name in re.findall(r"^\| (\d+) \| (\w+) \|", docs, re.M)}
    assert rows == header_codes()
