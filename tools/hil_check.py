#!/usr/bin/env python3
"""hil_check - the verdict of a hardware-in-the-loop run (tools/hil.sh).

    tools/hil_check.py RUN_DIR [--json OUT]

RUN_DIR holds the two-process trial over vcan (ctrl/, candump.log,
ctrl_stats.json, sim_stats.json) and the same trial on the host with
--hal=vbus (vbus/, vbus.log) and --hal=ode (ode/).  Checks:
  1. candump.log decodes fully with the DBC: every CRC and counter good, no
     unknown id, no wrong length, no frame lost (tools/can_inspect.py);
  2. both processes counted zero rejected frames and no time-out;
  3. the 4 ms frames on the vcan (SYNC, valve commands, sensor frames) are,
     byte for byte and in order per sender, those of the vbus run, and the two
     trial logs' ticks are identical (ARM/heartbeats are excluded: ARM is
     re-sent until the simulator process is up);
  4. the vcan trial matches the in-process --hal=ode trial within what the
     wire's quantisation explains: same fall/trot verdict, gait frequency
     within 1 %, joint positions within 0.01 rad over the first second.
Exit status: 0 all good, 1 a check failed, 2 bad input.
"""
import argparse
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import can_inspect  # noqa: E402
import hyq_log      # noqa: E402


def frames_from_first_sync(path):
    out, seen = [], False
    for t, arb, data, ext, rtr, err in can_inspect.read_log(path):
        if err:
            continue
        seen = seen or arb == 0x001
        if seen:
            out.append((arb, bytes(data)))
    return out


def tick_events(trial_dir):
    events, _trunc, _resync = hyq_log.iter_events(os.path.join(trial_dir, "trial.lcmlog"))
    return [d for ch, d in events if ch == "HYQ_TICK"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("run")
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    run = a.run
    need = ["candump.log", "ctrl/trial.lcmlog", "vbus/trial.lcmlog", "ode/trial.lcmlog", "vbus.log",
            "ctrl_stats.json", "sim_stats.json"]
    missing = [p for p in need if not os.path.isfile(os.path.join(run, p))]
    if missing:
        sys.stderr.write("hil_check: missing in %s: %s\n" % (run, ", ".join(missing)))
        return 2
    res, ok = {}, True

    def check(name, cond, detail):
        nonlocal ok
        ok &= bool(cond)
        res[name] = {"ok": bool(cond), "detail": detail}
        print("%-28s %s  %s" % (name, "ok  " if cond else "FAIL", detail))

    db = can_inspect.load_db()
    ins = can_inspect.Inspector(db)
    for fr in can_inspect.read_log(os.path.join(run, "candump.log")):
        ins.feed(*fr)
    r = ins.report()
    res["candump"] = r
    check("candump decodes, no errors", r["errors"] == 0 and r["frames"] > 0,
          "%d frames, %d errors, %d lost, bus load %.1f %% at 250 Hz (worst case)"
          % (r["frames"], r["errors"], r["lost"], r["bus_load_at_250hz_worst_pct"]))
    with open(os.path.join(run, "ctrl_stats.json")) as f:
        cs = json.load(f)
    with open(os.path.join(run, "sim_stats.json")) as f:
        ss = json.load(f)
    check("controller rejected nothing", cs["rejected"] == 0 and cs["timeouts"] == 0 and cs["lost"] == 0,
          "accepted %d, rejected %d, timeouts %d, rtt mean %.0f us" % (cs["accepted"], cs["rejected"],
                                                                      cs["timeouts"], cs["rtt_mean_us"]))
    check("simulator rejected nothing", ss["rejected"] == 0 and ss["missed_commands"] == 0 and ss["exit"] == 0,
          "accepted %d, rejected %d, missed commands %d" % (ss["accepted"], ss["rejected"], ss["missed_commands"]))

    # Per sender: the controller's frames and the nodes' frames each in order
    # (on a real bus the two senders' frames interleave as timing has it).
    a_all = frames_from_first_sync(os.path.join(run, "candump.log"))
    b_all = frames_from_first_sync(os.path.join(run, "vbus.log"))
    detail, same = [], True
    # ARM and heartbeats are left out: how often ARM is re-sent (and acknowledged
    # with heartbeats) depends on when the simulator process came up.
    ctrl_ids = {m.frame_id for m in db.messages if m.senders == ["CTRL"]}  # the DBC says who sends what
    cyclic = {m.frame_id for m in db.messages if m.cycle_time == 4}
    for who, pick in (("controller", lambda i: i in ctrl_ids and i in cyclic),
                      ("nodes", lambda i: i not in ctrl_ids and i in cyclic)):
        a_fr = [f for f in a_all if pick(f[0])]
        b_fr = [f for f in b_all if pick(f[0])]
        diff = next((i for i, (x, y) in enumerate(zip(a_fr, b_fr)) if x != y), None)
        same &= len(a_fr) == len(b_fr) and diff is None
        detail.append("%s %d/%d%s" % (who, len(a_fr), len(b_fr), "" if diff is None else " (differ at %d)" % diff))
    check("vcan frames == vbus frames", same, "4 ms frames byte for byte per sender: " + ", ".join(detail))
    ta, tb = tick_events(os.path.join(run, "ctrl")), tick_events(os.path.join(run, "vbus"))
    check("vcan trial == vbus trial", len(ta) == len(tb) > 0 and ta == tb,
          "%d vs %d ticks, bit for bit" % (len(ta), len(tb)))

    lc, lo = hyq_log.read_log(os.path.join(run, "ctrl")), hyq_log.read_log(os.path.join(run, "ode"))
    with open(os.path.join(run, "ctrl", "summary.json")) as f:
        sc = json.load(f)
    with open(os.path.join(run, "ode", "summary.json")) as f:
        so = json.load(f)
    n1 = min(250, lc.n_ticks, lo.n_ticks)
    dq1 = float(np.max(np.abs(lc.ticks["q"][:n1] - lo.ticks["q"][:n1]))) if n1 else float("nan")
    n = min(lc.n_ticks, lo.n_ticks)
    dq = float(np.max(np.abs(lc.ticks["q"][:n] - lo.ticks["q"][:n]))) if n else float("nan")
    fc, fo = sc["gait"]["test_freq_hz"], so["gait"]["test_freq_hz"]
    same = (sc["fell"] == so["fell"] and sc["gait"]["trotting"] == so["gait"]["trotting"]
            and fc is not None and fo is not None and abs(fc - fo) <= 0.01 * fo and dq1 < 0.01)
    check("vcan trial ~ ode trial", same,
          "fell %s/%s, trotting %s/%s, gait %.4f/%.4f Hz, max|dq| %.2g rad over 1 s (%.2g over the trial)"
          % (sc["fell"], so["fell"], sc["gait"]["trotting"], so["gait"]["trotting"], fc or 0, fo or 0, dq1, dq))
    res["ok"] = ok
    if a.json:
        with open(a.json, "w") as f:
            json.dump(res, f, indent=1)
    print("HIL %s" % ("PASSED" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
