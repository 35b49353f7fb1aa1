"""The paper's experiment with the real controller: the PSE arm of the 12-trial campaign
holds the gait in the default configuration, and the campaign tool runs real trials."""
import csv
import json
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
CAMPAIGN = [sys.executable, "-m", "hyqtools.campaign"]


def campaign(out, *args):
    if not (REPO / "hyq_ctrl").exists():
        pytest.fail("hyq_ctrl is missing: run `make sim` first")
    p = subprocess.run([*CAMPAIGN, "--out=%s" % out, "--jobs=2", *args],
                       capture_output=True, text=True, timeout=1800, cwd=REPO)
    assert p.returncode == 0, p.stderr
    with open(out / "results.csv") as f:
        return list(csv.DictReader(f))


def test_pse_arm_holds_the_gait_in_the_default_trial(tmp_path):
    """Issue: all six PSE trials of --seeds=1-6 hold the gait to 180 s, test NRMSE of the
    same order as training."""
    rows = campaign(tmp_path / "pse", "--stance=pse", "--seeds=1-6")
    assert len(rows) == 6
    for r in rows:
        assert r["status"] == "ok" and r["fell"] == "False", r
        s = json.loads((Path(r["dir"]) / "summary.json").read_text())
        assert s["simulated_s"] == 180 and s["gait"]["trotting"]
        assert s["nrmse"]["test"] < 2.0 * s["nrmse"]["train"], s["nrmse"]
        assert abs(s["gait"]["test_freq_hz"] - 1.6) < 0.05 * 1.6
    assert (tmp_path / "pse" / "summary.md").read_text().count("PSE") >= 1


def test_campaign_runs_both_arms_on_short_real_trials(tmp_path):
    rows = campaign(tmp_path / "short", "--stance=pse,rse", "--seeds=1-2", "--delays=0,20", "--plots",
                    "--", "--train=20", "--closing=5", "--test=5", "--delay-at=26")
    assert len(rows) == 8
    assert {r["stance"] for r in rows} == {"pse", "rse"}
    assert {r["delay_ticks"] for r in rows} == {"0", "20"}
    assert all(r["status"] == "ok" for r in rows)
    assert (tmp_path / "short" / "nrmse.png").stat().st_size > 10_000
    assert "Fisher" in (tmp_path / "short" / "summary.md").read_text()


def test_reference_trot_holds_180s_for_seeds_1_to_10_in_place_and_on_the_belt(tmp_path):
    """Foundation issue: the reference controller trots 180 s without falling for every seed
    1..10, in place and at 0.25 m/s, at the commanded frequency within 5 %."""
    rows = campaign(tmp_path / "target", "--stance=pse", "--seeds=1-10", "--speeds=0,0.25", "--no-plots",
                    "--", "--mode=target", "--duration=180")
    assert len(rows) == 20
    for r in rows:
        assert r["status"] == "ok" and r["fell"] == "False", r
        assert abs(float(r["test_freq_hz"]) - 1.6) < 0.05 * 1.6, r
