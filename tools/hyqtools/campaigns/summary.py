"""A campaign's tables: results.csv (one row per trial) and summary.md (failures per arm, Fisher's
exact test, per-speed and per-delay breakdowns, which trials failed and how)."""
import csv
from pathlib import Path

from hyqtools.campaigns.grid import STANCES
from hyqtools.campaigns import paired
from hyqtools.lib import firmware_params, stats
from hyqtools.lib import outcome as outcome_mod
from hyqtools.lib.outcome import DEFAULT_CRITERION, LABELS, OPERATOR, modes_of, outcome, tally

CSV_FIELDS = ("condition", "stance", "seed", "speed", "delay_ticks", "status", "criterion", "failure_mode", "failed",
              "fell", "fall_time_s", "lost_gait", "duty", "after_freq_hz", "after_swing_fraction",
              "after_saturation_share", "after_clamp_share", "after_height_excursion_share",
              "after_front_hind_phase_rad", "after_diagonal_phase_rad", "nrmse_test", "test_freq_hz", "phase_slip_max_rad", "phase_slip_final_rad",
              "phase_slip_slope_rad_s", "net_seed", "friction_mu", "contact_stiffness_n_m", "returncode", "wall_s",
              "dir")


def write_results_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else r.get(k)) for k in CSV_FIELDS})


def _median(vals):
    v = sorted(x for x in vals if x is not None)
    if not v:
        return None
    n = len(v)
    return v[n // 2] if n % 2 else 0.5 * (v[n // 2 - 1] + v[n // 2])


def _fmt(x, spec="%.4g"):
    return "-" if x is None else spec % x


def group(rows, key):
    out = {}
    for r in rows:
        out.setdefault(key(r), []).append(r)
    return out


def _arm_row(arm, g, rows, extra_key, modes):
    c = tally(rows)
    kept = c["completed"] - c["failed"]
    lo, hi = stats.wilson(kept, c["completed"])
    rate = "%d/%d [%.2f, %.2f]" % (kept, c["completed"], lo, hi) if c["completed"] else "-"
    cells = [arm.upper()] + (["%s" % g] if extra_key else []) + [
        "%d" % c[k] for k in ("trials", "completed")] + ["%d" % kept, "%d" % c["failed"]] + [
        "%d" % c[k] for k in ("crashed", "timeout")] + ["%d" % c[m] for m in modes] + [
        rate, _fmt(_median(r.get("nrmse_test") for r in rows)), _fmt(_median(r.get("test_freq_hz") for r in rows))]
    return "| " + " | ".join(cells) + " |"


def arm_table(rows_by_arm, extra_key=None):
    """Markdown lines: per arm (and per value of extra_key = (title, key(row))), how the trials
    ended: kept the gait, failed (and how: the modes of the rows' criterion), did not complete."""
    modes = modes_of([r for rows in rows_by_arm.values() for r in rows])
    head = (["arm"] + ([extra_key[0]] if extra_key else []) + ["trials", "completed", "kept the gait", "failed",
            "crashed", "timeout"] + [LABELS[m] for m in modes]
            + ["kept the gait [Wilson 95 %]", "median NRMSE test", "median test freq [Hz]"])
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for arm, rows in rows_by_arm.items():
        groups = group(rows, extra_key[1]) if extra_key else {None: rows}
        for g in sorted(groups, key=lambda x: (x is None, x)):
            lines.append(_arm_row(arm, g, groups[g], extra_key, modes))
    return lines


def compact(vals):
    """[1,2,3,5] -> '1-3,5'."""
    vals = sorted(vals)
    out, i = [], 0
    while i < len(vals):
        j = i
        while j + 1 < len(vals) and vals[j + 1] == vals[j] + 1:
            j += 1
        out.append(str(vals[i]) if i == j else "%d-%d" % (vals[i], vals[j]))
        i = j + 1
    return ",".join(out)


def _head(rows, grid, run_stats):
    return ["# HyQ campaign: PSE vs RSE", "",
            "Grid: stance %s, seeds %s, speeds %s m/s, delays [ticks] %s; %d trials, wall time %.1f s "
            "(%.2f trials/min)." % (
                ",".join(grid["stances"]), compact(grid["seeds"]), ",".join("%g" % v for v in grid["speeds"]),
                ",".join("controller default" if d is None else str(d) for d in grid["delays"]), len(rows),
                run_stats["wall_s"], run_stats["trials_per_min"]), "",
            _criterion_text(grid.get("criterion") or DEFAULT_CRITERION)
            % (firmware_params.FALL_MIN_HEIGHT_M, firmware_params.FALL_MAX_TILT_RAD), ""]


def _criterion_text(criterion):
    """What failing means under the campaign's criterion (hyqtools.lib.outcome)."""
    fell = "fell (trunk z < %g m or |roll|, |pitch| > %g rad)"
    if criterion == OPERATOR:
        # %%%% stays %% here and becomes % when the caller fills in the fall criterion
        violent = "a joint at its limit in > %g %%%% of the ticks, or the trunk off its height in > %g %%%%" % (
            100 * outcome_mod.VIOLENT_SATURATION_SHARE, 100 * outcome_mod.VIOLENT_HEIGHT_SHARE)
        how = (fell + ", was violent (" + violent + "), stood still or lost the trot's pattern, from 1 s after "
               "the disturbance to the end; a trot at a wrong frequency is a mode, not a failure")
    else:
        how = fell + " or lost the gait (did not trot from 1 s after the disturbance to the end)"
    return ("Criterion `%s`: a trial *failed* when it completed (exit 0, summary.json written) and %s; "
            "otherwise it *kept the gait* (docs/experiment.md, \"Metrics\"; hyqtools.lib.outcome decides). "
            "Crashed, timed-out and interrupted trials are listed but not counted as completed." % (criterion, how))


def _fisher_line(f):
    if not f:
        return "Fisher exact test: needs both arms (pse and rse) with completed trials."
    return ("Fisher exact test (two-sided), PSE vs RSE x failed vs not, completed trials: table %s, "
            "odds ratio %s, **p = %.4g**." % (f["table"], _fmt(f["odds_ratio"]), f["p_value"]))


def _trial_list(title, rows, detail):
    if not rows:
        return []
    return (["", "## %s" % title, "", "| trial | outcome |", "|---|---|"]
            + ["| %s | %s |" % (Path(r["dir"]).name, detail(r).replace("|", "/")) for r in rows])


def write_summary_md(path, rows, grid, run_stats):
    """summary.md of a campaign; returns its Fisher test (stats.fisher_failures)."""
    by_arm = {a: [r for r in rows if r["stance"] == a] for a in STANCES if any(r["stance"] == a for r in rows)}
    f = stats.fisher_failures(by_arm)
    L = _head(rows, grid, run_stats) + ["## Failures per arm", ""] + arm_table(by_arm) + ["", _fisher_line(f)]
    L += ["", "## Failures (fell or lost the gait) and bootstrap 95 % intervals over trials", ""]
    L += stats.arm_table(by_arm)
    if len(grid["speeds"]) > 1:
        L += ["", "## Per speed", ""] + arm_table(by_arm, ("speed [m/s]", lambda r: r["speed"]))
    if len(grid["delays"]) > 1:
        L += ["", "## Per delay", ""] + arm_table(by_arm, ("delay [ticks]", lambda r: r["delay_ticks"]))
    if grid.get("paired"):
        L += ["", "## Paired: each seed's network under every delay", "",
              "Each arm and seed trained its network once (the trials fork from one prefix) and was tested under "
              "every delay: each delay against %s ticks over the same networks (hyqtools.campaigns.paired)."
              % grid["delays"][0], ""] + paired.table(paired.compare(rows, grid["delays"]))
    L += _trial_list("Trials that failed", [r for r in rows if outcome(r).failed], lambda r: outcome(r).label)
    L += _trial_list("Trials that did not complete", [r for r in rows if not outcome(r).completed],
                     lambda r: "%s: %s" % (r["status"], r.get("error") or ""))
    L += ["", "NRMSE: r_k = sqrt(mean over the 16 network outputs of (y_target - y_pred)^2) / R, R = max - min "
          "of all 16 targets during training; NRMSE test = sqrt(mean r_k^2) over the test phase.", ""]
    Path(path).write_text("\n".join(L))
    return f
