"""hyqtools.sweep_report on synthetic campaign results."""
import csv
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
TOOL = [sys.executable, "-m", "hyqtools.sweep_report"]
COLS = ["stance", "seed", "speed", "delay_ticks", "status", "fell", "fall_time_s", "nrmse_test",
        "test_freq_hz", "phase_slip_final_rad", "returncode", "wall_s", "dir"]


def campaign(d, rows):
    d.mkdir()
    with open(d / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, COLS)
        w.writeheader()
        for r in rows:
            w.writerow({**{c: "" for c in COLS}, **r})
    return d


def row(stance, seed, delay, fell=False, status="ok"):
    return {"stance": stance, "seed": seed, "speed": 0, "delay_ticks": delay, "status": status,
            "fell": str(fell), "nrmse_test": 0.04 if stance == "pse" else 0.1, "test_freq_hz": 1.6,
            "phase_slip_final_rad": 0.0 if stance == "pse" else -1.0}


def test_figure_from_two_campaigns(tmp_path):
    a = campaign(tmp_path / "a", [row(s, k, d, fell=(s == "rse" and d == 20 and k < 3))
                                  for s in ("pse", "rse") for k in range(5) for d in (0, 20)])
    b = campaign(tmp_path / "b", [row("rse", 1, 40, status="crashed")])
    out = tmp_path / "fig.png"
    p = subprocess.run([*TOOL, str(a), str(b), "--out=%s" % out], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert out.stat().st_size > 20_000


def test_label_mode_and_errors(tmp_path):
    a = campaign(tmp_path / "p200", [row("pse", 1, 10), row("rse", 1, 10, fell=True)])
    out = tmp_path / "fig.png"
    ok = subprocess.run([*TOOL, str(a), "--x=label", "--label=200=%s" % a, "--out=%s" % out],
                        capture_output=True, text=True)
    assert ok.returncode == 0 and out.exists(), ok.stderr
    missing = subprocess.run([*TOOL, str(a), "--x=label", "--out=%s" % out], capture_output=True, text=True)
    assert missing.returncode == 2 and "--label" in missing.stderr
    nodir = subprocess.run([*TOOL, str(tmp_path / "none"), "--out=%s" % out], capture_output=True, text=True)
    assert nodir.returncode == 2 and "results.csv" in nodir.stderr
