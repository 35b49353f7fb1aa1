#!/usr/bin/env python3
"""can_inspect - traffic inspection of the HyQ bus with the DBC (the checks: hyqtools.can).

    .venv/bin/python -m hyqtools.can_inspect build/hil/candump.log            # a log: candump -l/-L .log, .asc, .blf, ...
    .venv/bin/python -m hyqtools.can_inspect --iface vcan0 --seconds 10       # live (a candump capture, then this analysis)
    .venv/bin/python -m hyqtools.can_inspect LOG --bus-auth KEYFILE           # an authenticated bus: check every MAC too
    .venv/bin/python -m hyqtools.can_inspect LOG --plot ENC_POS_LF.PosHFE LOADCELLS.GrfLF --plot-out f.png
    .venv/bin/python -m hyqtools.can_inspect LOG --check --json report.json   # exit 1 on any error
    .venv/bin/python -m hyqtools.can_inspect --budget                         # the DBC's bus-load budget, classic and CAN FD

Decodes every frame with hal/can/hyq.dbc (cantools) and checks it as a
receiver would (docs/can_protocol.md): its format against the DBC (classic
frame of the DBC's length, or -- an authenticated bus -- a CAN FD frame of the
secured length; each frame on its own, against the bus's form: the key's, or
without one the majority of the first frames'), the E2E CRC over the tick it
names, the MAC (with --bus-auth: a frame whose CRC holds and MAC fails is a
MAC failure -- all of them, with a wrong key; each session's frames under the
key its handshake's nonces give, SESSION_CTRL under the bus key, and an
earlier session's SESSION_CTRL a replay), freshness (a frame of an
earlier tick than the bus's is stale) and sequence (a frame of an earlier
tick than its message's newest is a replay, the same one again a repeat).
Frames missing from the capture (gaps ahead in a message's ticks or counters)
make the capture *lossy*, which is reported with the count but is not a bus
error: a capture can drop frames the receivers got (the receivers' own
counters tell).  The bus load is measured from the frames' time stamps
and their length on the wire, stuff bits counted exactly (hyqtools.can.wire);
for a lock-step log it is also given per control tick at the nominal 250 Hz.
Frames are analysed in the order of their time stamps (a capture can list
frames of two senders out of order).  Exit status: 0 ok, 1 errors found with
--check, 2 bad input.
"""
import argparse
import json
import os
import sys
import tempfile

from hyqtools.can import auth, capture, dbc, report
from hyqtools.can.budget import dbc_budget
from hyqtools.can.inspector import Inspector
from hyqtools.lib import cli


def main(argv=None):
    return cli.run("can_inspect", _main, argv)


def build_parser():
    ap = cli.Parser(prog="python -m hyqtools.can_inspect", description=__doc__.split("\n")[0],
                    formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("log", nargs="?", help="a CAN log (candump .log, .asc, .blf, ...)")
    ap.add_argument("--iface", help="inspect live traffic on this SocketCAN interface")
    ap.add_argument("--seconds", type=cli.real(1e-3, 1e6), default=10.0, help="live: how long to listen (default 10)")
    ap.add_argument("--capture", help="live: keep the candump capture here (default: a temporary file)")
    ap.add_argument("--bus-auth", metavar="KEYFILE",
                    help="the bus key: check every frame's MAC (each session's under the key its handshake gives)")
    ap.add_argument("--dbc", default=dbc.DBC)
    ap.add_argument("--plot", nargs="+", metavar="MSG.SIGNAL", default=[], help="plot these signals over time")
    ap.add_argument("--plot-out", default="can_signals.png", help="figure file for --plot")
    ap.add_argument("--json", help="also write the report as JSON here")
    ap.add_argument("--check", action="store_true",
                    help="exit 1 if any frame is in error (a lossy capture is not an error; see --max-missing)")
    ap.add_argument("--max-missing", type=cli.count(0, 1 << 62), default=None, metavar="N",
                    help="with --check: also exit 1 if more than N frames are missing from the capture")
    ap.add_argument("--budget", action="store_true", help="print the bus-load budget of the DBC schedule")
    return ap


class BadInput(Exception):
    """One line for stderr; exit status 2."""


def record(a):
    """--iface: candump's capture first (loading the DBC takes seconds in the VM): (path, dropped)."""
    if not a.iface:
        return a.log, None
    path = a.capture or tempfile.NamedTemporaryFile(suffix=".log", delete=False).name
    sys.stderr.write("can_inspect: recording %s for %.1f s (Ctrl-C ends it early)\n" % (a.iface, a.seconds))
    try:
        return path, capture.capture_live(a.iface, a.seconds, path)
    except OSError as e:
        if not a.capture:
            os.unlink(path)
        raise BadInput("--iface %s: %s" % (a.iface, str(e).replace("\n", " ")))


def load_db(a):
    try:
        return dbc.load_db(a.dbc)
    except Exception as e:
        raise BadInput("cannot read %s: %s" % (a.dbc, e))


def check_args(a, db):
    """--plot's signals in the DBC; the --bus-auth key (BadInput)."""
    for s in a.plot:
        msg, dot, sig = s.partition(".")
        try:
            db.get_message_by_name(msg).get_signal_by_name(sig)
        except Exception:
            raise BadInput("--plot %s: no such MESSAGE.SIGNAL in the DBC" % s)
    try:
        key = auth.read_key(a.bus_auth) if a.bus_auth else None
    except (OSError, ValueError) as e:
        raise BadInput("--bus-auth=%s: %s" % (a.bus_auth, e))
    return key


def inspect(a, db, key, path):
    """Every frame of the capture through the receivers' checks; the report (BadInput)."""
    ins = Inspector(db, a.plot, key=key)
    try:
        try:
            for fr in capture.in_time_order(capture.read_log(path, fd=True)):
                ins.feed(*fr)
        finally:
            if a.iface and not a.capture:
                os.unlink(path)
    except (OSError, ValueError) as e:
        raise BadInput("%s: %s" % (a.log or a.iface, str(e).replace("\n", " ")))
    if a.log and ins.frames + ins.error_frames == 0:
        raise BadInput("%s: no CAN frames in it (an empty or foreign file)" % a.log)
    return ins


def budget(a, db):
    b = report.print_budget(db)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"plain": b, "secured": dbc_budget(db, secured=True)}, f, indent=1)
    return 0


def _main(argv=None):
    a = build_parser().parse_args(argv)
    if bool(a.log) == bool(a.iface) and not a.budget:
        sys.stderr.write("can_inspect: give a log file or --iface (not both)\n")
        return 2
    try:
        path, dropped = record(a)
        db = load_db(a)
        if a.budget:
            return budget(a, db)
        ins = inspect(a, db, check_args(a, db), path)
    except BadInput as e:
        sys.stderr.write("can_inspect: %s\n" % e)
        return 2
    r = ins.report()
    if a.iface:
        r["capture_dropped"] = dropped            # None: not known (python-can)
        r["capture_kept_up"] = dropped == 0
    report.print_report(r)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(r, f, indent=1)
    if a.plot:
        report.plot_signals(db, ins, a.plot, a.plot_out)
    failed = r["errors"] or r["frames"] == 0 or (a.max_missing is not None and r["missing_frames"] > a.max_missing)
    return 1 if a.check and failed else 0


if __name__ == "__main__":
    sys.exit(main())
