#!/usr/bin/env python3
"""Estimated Cortex-M4 cycles per controller tick from a qemu execution trace.

qemu counts instructions, not cycles.  This script replays the trace of
`qemu -d in_asm,exec,nochain` (every translated block's instructions, then
every executed block in order) through a per-instruction timing model of the
Cortex-M4 (the TRM's cycle counts, simplified below), over the instructions
between the harness's two counter reads around hyq_ctrl_step(), i.e. exactly
the ticks the SysTick counter measures.  Prints one JSON object:
instructions (to check against the counter), modelled cycles, CPI per tick.

Model (Cortex-M4 TRM, table "Cortex-M4 instruction set summary" and the FPU's):
  ALU, MUL/MLA, SMULL/SMLAL, IT, VADD/VSUB/VMUL/VABS/VNEG/VCMP/VCVT/VMOV   1
  DSP extension: SMLAD/SMLSD/SMLABB.. (dual 16-bit MAC), SXTB16/UXTB16    1
  LDR/STR (any width), VLDR/VSTR                               2, 1 when it follows
                                                               another load/store (pipelined)
  LDRD/STRD                                                    3 (2 pipelined)
  LDM/STM/PUSH/POP, VLDM/VSTM/VPUSH/VPOP                       1 + registers
  VMLA/VMLS/VFMA/VFMS/VNMLA/...                                3
  VDIV, VSQRT                                                  14
  SDIV/UDIV                                                    7 (2..12)
  branch taken (also BL, BX, POP/LDM into pc)                  +2 pipeline refill
No wait states: RAM has none, and code is assumed to run from the ART
accelerator's cache/prefetch at 168 MHz (hot loops are a few hundred bytes).
Expect +-15 %: the real core overlaps some of these and stalls elsewhere.

usage: cycle_model.py TRACE.log [--skip K]   (K: leave the first K ticks out)
"""
import json
import re
import sys

IN_RE = re.compile(r"^0x([0-9a-f]+):\s+((?:[0-9a-f]{4}\s?){1,2})\s+(\S+)\s*(.*)$")
TRACE_RE = re.compile(r"^Trace \d+: (0x[0-9a-f]+) \[[0-9a-f]+/([0-9a-f]+)/[0-9a-f]+/[0-9a-f]+\]\s*(\S*)")
CC = ("eq", "ne", "cs", "hs", "cc", "lo", "mi", "pl", "vs", "vc", "hi", "ls", "ge", "lt", "gt", "le", "al")

ONE = {"add", "adc", "sub", "sbc", "rsb", "mov", "mvn", "movw", "movt", "cmp", "cmn", "tst", "teq", "and",
       "orr", "orn", "eor", "bic", "lsl", "lsr", "asr", "ror", "rrx", "mul", "mla", "mls", "smull", "umull",
       "smlal", "umlal", "ubfx", "sbfx", "bfi", "bfc", "uxtb", "uxth", "sxtb", "sxth", "clz", "rev", "sel",
       "uadd8", "adr", "addw", "subw", "nop", "pld", "it", "itt", "ite", "ittt", "itte", "itet", "itee",
       "itttt", "ittte", "ittet", "ittee", "itett", "itete", "iteet", "iteee", "usat", "ssat",
       "vadd", "vsub", "vmul", "vnmul", "vabs", "vneg", "vcmp", "vcmpe", "vcvt", "vcvtr", "vmov", "vmrs",
       "vmsr", "dsb", "isb", "dmb", "bkpt",
       "smlad", "smladx", "smlsd", "smlabb", "smlabt", "smlatb", "smlatt", "smuad", "sxtb16", "uxtb16",
       "sxtab16", "uxtab16"}
LOADSTORE = {"ldr", "ldrb", "ldrh", "ldrsb", "ldrsh", "ldrex", "str", "strb", "strh", "strex", "vldr", "vstr"}
DOUBLE_LS = {"ldrd", "strd"}
MULTI = {"ldm", "ldmia", "ldmdb", "ldmfd", "stm", "stmia", "stmdb", "stmfd", "push", "pop", "vldmia", "vldmdb",
         "vstmia", "vstmdb", "vpush", "vpop", "vldm", "vstm"}
MAC3 = {"vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"}
LONG = {"vdiv": 14, "vsqrt": 14, "sdiv": 7, "udiv": 7}
BRANCH = {"b", "bl", "bx", "blx", "cbz", "cbnz", "tbb", "tbh"}
KNOWN = ONE | LOADSTORE | DOUBLE_LS | MULTI | MAC3 | set(LONG) | BRANCH


def base_of(mnemonic):
    m = mnemonic.split(".")[0]
    for cand in (m, m[:-2] if m[-2:] in CC else None, m[:-1] if m.endswith("s") else None,
                 m[:-3] if m[-2:] in CC and m[-3:-2] == "s" else None):
        if cand and cand in KNOWN:
            return cand
    return m


def n_regs(ops):
    inside = ops[ops.find("{") + 1:ops.find("}")]
    n = 0
    for part in inside.split(","):
        part = part.strip()
        if "-" in part:
            a, b = part.split("-")
            n += int(b[1:]) - int(a[1:]) + 1
        elif part:
            n += 1
    return n


def insn_cost(base, ops, prev_ls):
    """Cycles without the taken-branch refill; and whether this is a single load/store."""
    if base in LOADSTORE:
        return (1 if prev_ls else 2), True
    if base in DOUBLE_LS:
        return (2 if prev_ls else 3), True
    if base in MULTI:
        return 1 + n_regs(ops), False
    if base in MAC3:
        return 3, False
    if base in LONG:
        return LONG[base], False
    return 1, False


def writes_pc(base, ops):
    return (base in ("pop", "ldm", "ldmia", "ldmfd") and "pc" in ops) or (base in ("ldr",) and ops.startswith("pc"))


def main():
    blocks, pending, unknown = {}, None, {}
    cur = None
    executed = []          # (block, pc) in execution order
    skip = int(sys.argv[3]) if len(sys.argv) > 3 and sys.argv[2] == "--skip" else 1
    with open(sys.argv[1], errors="replace") as f:
        for line in f:
            if line.startswith("IN:"):
                cur = []
                continue
            if cur is not None:
                m = IN_RE.match(line)
                if m:
                    addr, hexes, mnem, ops = m.groups()
                    size = 2 * len(hexes.split())
                    cur.append((int(addr, 16), size, base_of(mnem), ops))
                    continue
                if line.strip() == "":
                    pending, cur = cur, None
                    continue
            m = TRACE_RE.match(line)
            if m:
                host, pc, name = m.group(1), int(m.group(2), 16), m.group(3)
                if host not in blocks and pending is not None:
                    blocks[host] = (pending, name)
                    pending = None
                if host in blocks:
                    executed.append((host, pc))
    ticks = []
    by_fn = {}             # function (symbol of the block) -> [insns, cycles], over all ticks
    inside, insns, cycles = False, 0, 0
    for i, (host, pc) in enumerate(executed):
        body, name = blocks[host]
        if name == "io_since" and inside:
            ticks.append((insns, cycles))
            inside = False
        if inside and len(ticks) >= skip:
            prev_ls = False
            for k, (addr, size, base, ops) in enumerate(body):
                if base not in KNOWN:
                    unknown[base] = unknown.get(base, 0) + 1
                c, prev_ls = insn_cost(base, ops, prev_ls)
                last = k == len(body) - 1
                if last and (base in BRANCH or writes_pc(base, ops)) and i + 1 < len(executed):
                    if executed[i + 1][1] != addr + size:      # it went elsewhere: taken
                        c += 2
                cycles += c
                insns += 1
                acc = by_fn.setdefault(name, [0, 0])
                acc[0] += 1
                acc[1] += c
        if name == "io_mark":
            inside, insns, cycles = True, 0, 0
    # the first tick is left out (skip >= 1): the first call can take one-time paths
    body = ticks[skip:]
    n = len(body)
    ins = sum(t[0] for t in body) / n
    cyc = sum(t[1] for t in body) / n
    total = sum(v[1] for v in by_fn.values()) or 1
    top = sorted(by_fn.items(), key=lambda kv: -kv[1][1])[:12]
    print(json.dumps({"ticks": n, "insns_per_tick": round(ins), "model_cycles_per_tick": round(cyc),
                      "cpi": round(cyc / ins, 3),
                      "cycle_share_by_function": {k: round(v[1] / total, 4) for k, v in top},
                      "unknown_mnemonics": unknown}))


if __name__ == "__main__":
    main()
