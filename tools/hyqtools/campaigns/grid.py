"""A campaign's grid: the arms, seeds, speeds and delays it runs, and each trial's command line."""
import math
import sys
from pathlib import Path

STANCES = ("pse", "rse")


class UsageError(Exception):
    pass


def parse_int_list(text, what):
    """'1-6,9,12-13' -> [1, 2, 3, 4, 5, 6, 9, 12, 13] (order kept, duplicates dropped)."""
    out = []
    for part in str(text).split(","):
        part = part.strip()
        if not part:
            raise UsageError("empty item in %s %r" % (what, text))
        try:
            if "-" in part:
                a, b = part.split("-", 1)
                lo, hi = int(a), int(b)
                if hi < lo:
                    raise UsageError("%s range %r goes backwards" % (what, part))
                out += list(range(lo, hi + 1))
            else:
                out.append(int(part))
        except (ValueError, TypeError):
            raise UsageError("bad %s %r: expected integers or ranges like 1-6" % (what, part))
    if any(v < 0 for v in out):
        raise UsageError("%s must not be negative" % what)
    return list(dict.fromkeys(out))


def parse_float_list(text, what):
    try:
        vals = [float(p) for p in str(text).split(",")]
    except ValueError:
        raise UsageError("bad %s %r: expected numbers separated by commas" % (what, text))
    if any(not math.isfinite(v) for v in vals):
        raise UsageError("%s must be finite" % what)
    return list(dict.fromkeys(vals))


def parse_stances(text):
    vals = [s.strip().lower() for s in str(text).split(",")]
    bad = [s for s in vals if s not in STANCES]
    if bad:
        raise UsageError("bad --stance %r: choose from %s" % (",".join(bad), ",".join(STANCES)))
    return list(dict.fromkeys(vals))


def split_ctrl_options(argv):
    """(own arguments, CTRL-OPTIONS after --) of a command line (sys.argv if None)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if "--" not in argv:
        return argv, []
    i = argv.index("--")
    return argv[:i], argv[i + 1:]


def trial_dirname(stance, seed, speed, delay):
    return "%s-s%d-v%g-d%s" % (stance, seed, speed, "def" if delay is None else delay)


def expand_grid(stances, seeds, speeds, delays, out_dir, condition=""):
    """One spec dict per trial, arms outermost so each arm's trials are contiguous."""
    specs = []
    for st in stances:
        for d in delays:
            for v in speeds:
                for s in seeds:
                    specs.append({"condition": condition, "stance": st, "seed": s, "speed": v, "delay": d,
                                  "dir": str(Path(out_dir).resolve() / trial_dirname(st, s, v, d))})
    return specs


def trial_command(ctrl, spec, extra):
    cmd = [str(ctrl), "--hal=ode", "--stance=%s" % spec["stance"], "--seed=%d" % spec["seed"],
           "--speed=%g" % spec["speed"]]
    if spec["delay"] is not None:
        cmd.append("--delay-ticks=%d" % spec["delay"])
    if spec.get("drop_log"):
        cmd.append("--no-log")
    return cmd + ["--out=%s" % spec["dir"], "--no-plots", "--quiet"] + list(extra)
