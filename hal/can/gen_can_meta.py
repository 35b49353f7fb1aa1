#!/usr/bin/env python3
"""Generates build/gen/can/hyq_can_meta.h from the DBC: what cantools' C
generator does not emit but the E2E layer and the range clamps need
(per-message index, data ID, sender and receivers; per-signal physical
limits).  The DBC stays the only place these numbers are written.

Usage: gen_can_meta.py hal/can/hyq.dbc OUT.h
"""
import sys

import cantools


def c_float(x):
    t = "%.9g" % float(x)
    if "." not in t and "e" not in t:
        t += ".0"
    return "(%sf)" % t


def c_name(name):
    # cantools' C generator spells signal names in snake case; use its helper
    # so the macro names line up with hyq_can.h.
    from cantools.database.can.c_source import camel_to_snake_case
    return camel_to_snake_case(name).upper()


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: gen_can_meta.py DBC OUT.h")
    db = cantools.database.load_file(sys.argv[1])
    nodes = [n.name for n in db.nodes]
    msgs = sorted(db.messages, key=lambda m: m.frame_id)
    baud = db.dbc.attributes["Baudrate"].value
    out = []
    w = out.append
    w("/* GENERATED from %s by hal/can/gen_can_meta.py -- do not edit. */" % sys.argv[1])
    w("#ifndef HYQ_CAN_META_H\n#define HYQ_CAN_META_H\n")
    w("#define HYQ_CAN_BAUDRATE %du" % baud)
    w("#define HYQ_CAN_NUM_MESSAGES %du" % len(msgs))
    w("#define HYQ_CAN_NUM_NODES %du\n" % len(nodes))
    for i, n in enumerate(nodes):
        w("#define HYQ_CAN_NODE_%s %du" % (n, i))
    w("")
    w("/* Message indices (ascending frame id). */")
    w("enum hyq_can_msg_index {")
    for i, m in enumerate(msgs):
        w("    HYQ_CAN_IDX_%s = %d," % (m.name, i))
    w("};\n")
    w("/* X(NAME, frame id, length, E2E data id, cycle ms, sender node, receiver node mask) */")
    w("#define HYQ_CAN_MESSAGES(X) \\")
    for m in msgs:
        data_id = m.dbc.attributes["E2E_DataID"].value
        if not (0 <= data_id <= 255):
            sys.exit("%s: E2E_DataID out of range" % m.name)
        rx = set()
        for s in m.signals:
            rx |= set(s.receivers)
        mask = sum(1 << nodes.index(r) for r in rx)
        w("    X(%s, 0x%03Xu, %du, %du, %du, %du, 0x%02Xu) \\" % (
            m.name, m.frame_id, m.length, data_id, m.cycle_time or 0, nodes.index(m.senders[0]), mask))
    w("\n")
    w("/* Physical limits of every signal (clamp before encoding). */")
    for m in msgs:
        for s in m.signals:
            base = "HYQ_CAN_%s_%s" % (m.name, c_name(s.name))
            w("#define %s_MIN %s" % (base, c_float(s.minimum)))
            w("#define %s_MAX %s" % (base, c_float(s.maximum)))
    w("\n#endif")
    with open(sys.argv[2], "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
