"""The campaign's statistics, defined once (docs/experiment.md, "Campaign statistics"):
failure counts (what a failure is: hyqtools.lib.outcome), bootstrap 95 % intervals over
trials, Fisher's exact test on failures between the arms, the experiment's verdict. Used by
hyqtools.campaign (summary.md), hyqtools.campaign_report (several campaigns in one table) and
hyqtools.physics_study.

Rows are results.csv rows (strings) or the campaign's own dicts (Python values)."""
import math

import numpy as np

from hyqtools.lib.outcome import outcome, tally

BOOTSTRAP_RESAMPLES = 10_000
BOOTSTRAP_SEED = 20190611      # fixed: the same rows give the same interval
STANCES = ("pse", "rse")


def as_float(v):
    if v is None or v == "":
        return None
    try:
        x = float(v)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def bootstrap_ci(values, stat=np.median, resamples=BOOTSTRAP_RESAMPLES, seed=BOOTSTRAP_SEED, level=0.95):
    """(statistic, lo, hi): the statistic of the values and its percentile bootstrap interval
    over trials (resampled with replacement, fixed seed). (None, None, None) without values;
    one value gives a zero-width interval."""
    x = np.asarray([v for v in (as_float(v) for v in values) if v is not None], np.float64)
    if x.size == 0:
        return None, None, None
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, x.size, size=(resamples, x.size))
    boot = stat(x[idx], axis=1)
    a = (1.0 - level) / 2.0
    return float(stat(x)), float(np.quantile(boot, a)), float(np.quantile(boot, 1.0 - a))


def wilson(k, n, z=1.959963984540054):
    """Wilson score interval (lo, hi) of a binomial proportion k/n; (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return max(0.0, c - h), min(1.0, c + h)


def arm_failures(rows):
    """(failures, completed trials, falls, lost gait) of one arm's rows."""
    c = tally(rows)
    return c["failed"], c["completed"], c["fell"], c["lost_gait"]


def fisher_exact(table):
    """Two-sided Fisher exact test of a 2x2 table: (sample odds ratio, p), as
    scipy.stats.fisher_exact returns them (test_tools_campaign.py compares the
    two), in exact integer arithmetic: the p-value sums the hypergeometric
    probabilities of every table with the observed margins that is no more
    likely than the observed one.  Written out because importing scipy.stats
    alone costs ~2 s of CPU, a fifth of the 12-trial campaign (issue 12)."""
    (a, b), (c, d) = table
    if 0 in (a + b, c + d, a + c, b + d):
        return float("nan"), 1.0
    odds = a * d / (b * c) if b > 0 and c > 0 else float("inf")
    r1, r2, c1 = a + b, c + d, a + c
    weight = lambda x: math.comb(r1, x) * math.comb(r2, c1 - x)   # noqa: E731  (proportional to the pmf)
    w_obs = weight(a)
    xs = range(max(0, c1 - r2), min(r1, c1) + 1)
    num = sum(w for w in map(weight, xs) if w <= w_obs)
    return odds, min(1.0, num / math.comb(r1 + r2, c1))


def fisher_failures(rows_by_arm):
    """Two-sided Fisher exact test, PSE vs RSE x failed vs not (completed trials):
    {table, odds_ratio, p_value}, or None without both arms."""
    if not all(rows_by_arm.get(a) for a in STANCES):
        return None
    table = []
    for a in STANCES:
        f, n, _, _ = arm_failures(rows_by_arm[a])
        table.append([f, n - f])
    if sum(map(sum, table)) == 0:
        return None
    odds, p = fisher_exact(table)
    return {"table": table, "odds_ratio": float(odds), "p_value": float(p)}


def mcnemar_exact(pairs):
    """McNemar's exact test on paired yes/no outcomes [(a, b), ...] (pairs with a None are left
    out): (b_only, a_only, two-sided p), the p of the binomial test of the discordant pairs at
    1/2, in exact integer arithmetic."""
    a_only = sum(1 for a, b in pairs if a is not None and b is not None and a and not b)
    b_only = sum(1 for a, b in pairs if a is not None and b is not None and b and not a)
    n, k = a_only + b_only, min(a_only, b_only)
    if n == 0:
        return b_only, a_only, 1.0
    tail = sum(math.comb(n, i) for i in range(k + 1))
    return b_only, a_only, min(1.0, 2.0 * tail / 2 ** n)


# docs/experiment.md, "Decision rule": the paper's result in one condition (pre-registration 1:
# PSE fails in at most 2 of 20; pre-registration 2 passes its 3 of 30).
VERDICT_P = 0.05
VERDICT_PSE_MAX_FAILURES = 2


def verdict(rows_by_arm, pse_max_failures=VERDICT_PSE_MAX_FAILURES):
    """'reproduced' (RSE fails more often than PSE, Fisher p < 0.05, and PSE fails in at most
    pse_max_failures trials), 'reversed' (PSE fails more often, p < 0.05) or 'not reproduced';
    None without both arms."""
    if not all(rows_by_arm.get(a) for a in STANCES):
        return None
    f = fisher_failures(rows_by_arm)
    if f is None or f["p_value"] >= VERDICT_P:
        return "not reproduced"
    (pse, _), (rse, _) = f["table"]
    if rse > pse:
        return "reproduced" if pse <= pse_max_failures else "not reproduced"
    return "reversed"


def fmt_ci(ci, spec="%.4g"):
    est, lo, hi = ci
    return "-" if est is None else (spec + " [" + spec + ", " + spec + "]") % (est, lo, hi)


METRIC_COLUMNS = (("nrmse_test", "NRMSE test"), ("test_freq_hz", "test freq [Hz]"),
                  ("phase_slip_final_rad", "phase slip final [rad]"))
TABLE_HEAD = ("n", "falls", "lost gait", "failures", "Fisher p (failures)") + tuple(
    "median %s [95 %% CI]" % name for _, name in METRIC_COLUMNS)


def arm_summary(rows_by_arm):
    """{arm: {n, falls, lost_gait, failures, fisher_p, <metric>: (median, lo, hi)}} over the
    completed trials of each arm; fisher_p is the same for both arms (None without both)."""
    f = fisher_failures(rows_by_arm)
    out = {}
    for arm, rows in rows_by_arm.items():
        done = [r for r in rows if outcome(r).completed]
        fails, n, falls, lost = arm_failures(rows)
        d = {"n": n, "falls": falls, "lost_gait": lost, "failures": fails, "fisher_p": f["p_value"] if f else None}
        for col, _ in METRIC_COLUMNS:
            d[col] = bootstrap_ci([r.get(col) for r in done])
        out[arm] = d
    return out


def table_cells(d):
    return ["%d" % d["n"], "%d" % d["falls"], "%d" % d["lost_gait"], "%d/%d" % (d["failures"], d["n"]),
            "-" if d["fisher_p"] is None else "%.4g" % d["fisher_p"]] + [fmt_ci(d[c]) for c, _ in METRIC_COLUMNS]


def arm_table(rows_by_arm, first=("arm",), label=lambda arm: (arm.upper(),)):
    """Markdown lines: one row per arm (first columns from label(arm))."""
    head = list(first) + list(TABLE_HEAD)
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for arm, d in arm_summary(rows_by_arm).items():
        lines.append("| " + " | ".join(list(label(arm)) + table_cells(d)) + " |")
    return lines
