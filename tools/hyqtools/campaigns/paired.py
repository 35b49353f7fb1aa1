"""The paired design (campaign --paired): each arm and seed trains its network once and tests it
under every level of the factor (the delay: the trials fork from one prefix, hyqtools.campaigns.
forks), so the levels are compared on the very same networks.  Per arm, each level against the
first (the reference): the exact McNemar test of failures over the seeds' pairs, and the paired
differences (level - reference) of the test NRMSE and frequency with bootstrap 95 % intervals over
the pairs; beside them the unpaired Fisher exact test of the same trials, which ignores the pairing.
Failures are hyqtools.lib.outcome's; a pair counts where both trials completed."""
from hyqtools.lib import stats
from hyqtools.lib.outcome import outcome


def _by_seed(rows):
    return {(r["seed"], r["speed"]): r for r in rows}


def _diffs(pairs, key):
    d = []
    for a, b in pairs:
        x, y = stats.as_float(a.get(key)), stats.as_float(b.get(key))
        if x is not None and y is not None:
            d.append(x - y)
    return stats.bootstrap_ci(d, stat=lambda v, axis=None: v.mean(axis=axis)) + (len(d),)


def _pairs(rows, arm, level, ref_level):
    """(level's row, reference's row) of each seed and speed where both completed."""
    here = _by_seed([r for r in rows if r["stance"] == arm and r["delay_ticks"] == level])
    ref = _by_seed([r for r in rows if r["stance"] == arm and r["delay_ticks"] == ref_level])
    return [(here[k], ref[k]) for k in sorted(here)
            if k in ref and outcome(here[k]).completed and outcome(ref[k]).completed]


def _level(arm, level, ref_level, pairs):
    fails = [(outcome(a).failed, outcome(b).failed) for a, b in pairs]
    c, b, mcnemar_p = stats.mcnemar_exact(fails)   # fail only at the reference, only at the level
    f_here, f_ref, n = sum(x for x, _ in fails), sum(y for _, y in fails), len(pairs)
    fisher_p = stats.fisher_exact([[f_here, n - f_here], [f_ref, n - f_ref]])[1] if n else None
    return {"arm": arm, "level": level, "reference": ref_level, "pairs": n, "failed_level": f_here,
            "failed_reference": f_ref, "only_level": b, "only_reference": c, "mcnemar_p": mcnemar_p,
            "fisher_p_unpaired": fisher_p, "nrmse_diff": _diffs(pairs, "nrmse_test"),
            "freq_diff_hz": _diffs(pairs, "test_freq_hz")}


def compare(rows, levels):
    """One dict per arm and level but the first: pairs, failures of each, discordant pairs,
    McNemar p, unpaired Fisher p, mean paired differences of NRMSE and frequency [lo, hi]."""
    return [_level(arm, level, levels[0], _pairs(rows, arm, level, levels[0]))
            for arm in sorted({r["stance"] for r in rows}) for level in levels[1:]]


def _ci(d):
    m, lo, hi, n = d
    return "-" if m is None else "%.4g [%.4g, %.4g] (n %d)" % (m, lo, hi, n)


def table(results, factor="delay [ticks]"):
    """Markdown lines of compare()'s results."""
    head = ["arm", factor, "vs", "pairs", "failed (level / ref)", "discordant (level only / ref only)",
            "McNemar exact p", "Fisher p (unpaired)", "NRMSE level - ref, mean [95 %]",
            "freq level - ref [Hz], mean [95 %]"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in results:
        lines.append("| " + " | ".join([
            r["arm"].upper(), str(r["level"]), str(r["reference"]), str(r["pairs"]),
            "%d / %d" % (r["failed_level"], r["failed_reference"]), "%d / %d" % (r["only_level"], r["only_reference"]),
            "%.4g" % r["mcnemar_p"], "-" if r["fisher_p_unpaired"] is None else "%.4g" % r["fisher_p_unpaired"],
            _ci(r["nrmse_diff"]), _ci(r["freq_diff_hz"])]) + " |")
    return lines
