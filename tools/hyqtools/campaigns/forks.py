"""Forking a campaign's trials from shared prefixes (docs/checkpoints.md, "Campaigns that fork").

The trials of one arm, seed and speed that differ only in the delay disturbance run the very same
trial up to the disturbance's start (--delay-ticks acts from --delay-at on: its row's acts_from in
tools/hyq_ctrl/options.c).  Such a group runs that prefix once (`--checkpoint-at=T
--checkpoint-stop`) and every member from its checkpoint (`--resume=FILE --delay-ticks=K`): the
same log and summary, bit for bit, as the member run whole, at 1 - T / trial of the cost.

Every run (prefix or trial) leaves DIR/campaign_done.json when it ended well, with its command
and the trial program's SHA-256: a campaign run again over the same --out takes those rows as
they are, and runs only what is missing (a killed campaign resumes).
"""
import hashlib
from pathlib import Path

from hyqtools.campaigns.grid import trial_command
from hyqtools.lib.firmware_params import DELAY_AT_S, TICK_HZ

PREFIX_DIR = "_prefixes"


def program_sha(ctrl):
    """SHA-256 of the trial program: a finished run is reused only by the same program."""
    h = hashlib.sha256()
    with open(ctrl, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def fork_time(extra):
    """Where a group's members part: the disturbance's start (the last --delay-at of the
    controller options, else the firmware's), on the tick."""
    at = DELAY_AT_S
    for i, a in enumerate(extra):
        if a.startswith("--delay-at="):
            at = float(a.split("=", 1)[1])
        elif a == "--delay-at" and i + 1 < len(extra):
            at = float(extra[i + 1])
    return round(at * TICK_HZ) / TICK_HZ


def checkpoint_name(t):
    """The file --checkpoint-at=t writes (tools/hyq_ctrl/trial_checkpoint.c: tS.ckpt)."""
    return "t%.3f.ckpt" % t


def group_key(spec):
    return (spec.get("condition", ""), spec["stance"], spec["seed"], spec["speed"])


def plan(specs, ctrl, extra, out, stamp):
    """(prefixes, first, forks): the prefix runs [(spec, cmd)] and the trials that need none
    [(spec, cmd)], then the forks [(spec, cmd, prefix index)].  Groups of one, and trials of the
    controller's default delay, run whole."""
    groups = {}
    for s in specs:
        groups.setdefault(group_key(s) if s["delay"] is not None else ("whole", id(s)), []).append(s)
    t = fork_time(extra)
    prefixes, first, forks = [], [], []
    for key, members in groups.items():
        if len(members) < 2:
            first += [(dict(s, stamp=stamp), trial_command(ctrl, s, extra)) for s in members]
            continue
        m = members[0]
        pdir = Path(out).resolve() / PREFIX_DIR / ("%s-s%d-v%g%s" % (m["stance"], m["seed"], m["speed"],
                                                                       "-" + m["condition"] if m["condition"] else ""))
        pspec = dict(m, dir=str(pdir), stamp=stamp)   # with a log unless its forks write none
        pcmd = trial_command(ctrl, pspec, extra) + ["--checkpoint-at=%g" % t, "--checkpoint-stop"]
        ckpt = pdir / checkpoint_name(t)
        for s in members:
            forks.append((dict(s, stamp=stamp), [str(ctrl), "--resume=%s" % ckpt, "--delay-ticks=%d" % s["delay"],
                                                 *(["--no-log"] if s.get("drop_log") else []),
                                                 "--out=%s" % s["dir"], "--no-plots", "--quiet"], len(prefixes)))
        prefixes.append((pspec, pcmd))
    return prefixes, first, forks
