"""The paired design (issue 26 item 3): exact McNemar for failures and paired differences of NRMSE
and frequency per level against the reference level, beside the unpaired Fisher test; and
hyqtools.campaign --paired end to end (its trials fork from each seed's one prefix)."""
import json
import subprocess
import sys
from pathlib import Path

import pytest
from scipy.stats import binomtest

from hyqtools.campaigns import paired
from hyqtools.lib import stats

REPO = Path(__file__).resolve().parents[2]


def row(seed, delay, failed, nrmse, freq, stance="rse", status="ok"):
    return {"stance": stance, "seed": seed, "speed": 0.0, "delay_ticks": delay, "status": status,
            "fell": failed, "lost_gait": False, "nrmse_test": nrmse, "test_freq_hz": freq}


def test_compare_pairs_each_seed_with_its_own_reference():
    # 8 seeds: at delay 20 seeds 1-6 fail, at 0 only seeds 5-7: discordant 4 (level only) / 1 (ref only)
    rows = [row(s, 0, s in (5, 6, 7), 0.1 + 0.01 * s, 1.6) for s in range(1, 9)]
    rows += [row(s, 20, s <= 6, 0.1 + 0.01 * s + 0.05, 1.5) for s in range(1, 9)]
    rows += [row(9, 20, True, 0.3, 1.0)]                      # no partner at the reference: not a pair
    rows += [row(8, 40, True, None, None, status="crashed")]  # did not complete: not a pair
    (r20, r40) = paired.compare(rows, [0, 20, 40])
    assert (r20["pairs"], r20["failed_level"], r20["failed_reference"]) == (8, 6, 3)
    assert (r20["only_level"], r20["only_reference"]) == (4, 1)
    assert r20["mcnemar_p"] == pytest.approx(binomtest(1, 5, 0.5).pvalue)
    assert r20["fisher_p_unpaired"] == pytest.approx(stats.fisher_exact([[6, 2], [3, 5]])[1])
    m, lo, hi, n = r20["nrmse_diff"]
    assert n == 8 and m == pytest.approx(0.05) and lo == pytest.approx(0.05) and hi == pytest.approx(0.05)
    assert r20["freq_diff_hz"][0] == pytest.approx(-0.1)
    assert r40["pairs"] == 0 and r40["mcnemar_p"] == 1.0
    assert len(paired.table([r20, r40])) == 4


def test_paired_campaign_end_to_end(tmp_path):
    ctrl = REPO / "hyq_ctrl"
    if not ctrl.exists():
        pytest.fail("%s is missing: run `make sim` first" % ctrl)
    out = tmp_path / "p"
    p = subprocess.run([sys.executable, "-m", "hyqtools.campaign", "--stance=rse", "--seeds=1-2", "--delays=0,30",
                        "--paired", "--jobs=2", "--out=%s" % out, "--", "--train=4", "--closing=2", "--test=4",
                        "--delay-at=8", "--delay-for=1"], capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    camp = json.loads((out / "campaign.json").read_text())
    assert camp["forked"]["prefixes"] == 2 and camp["forked"]["forks"] == 4
    (r,) = camp["paired"]
    assert (r["arm"], r["level"], r["reference"], r["pairs"]) == ("rse", 30, 0, 2)
    assert r["nrmse_diff"][0] != 0.0   # the delay changed what the same network did
    assert "## Paired: each seed's network under every delay" in (out / "summary.md").read_text()


def test_paired_needs_two_delays(tmp_path):
    p = subprocess.run([sys.executable, "-m", "hyqtools.campaign", "--paired", "--delays=5", "--out=%s" % tmp_path],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 2 and "--paired needs at least 2 --delays" in p.stderr
