#!/usr/bin/env python3
"""Flash and RAM of the Cortex-M4F image, and the controller's RAM part by part.

make firmware-arm runs it; prints the JSON that becomes build/firmware-arm.json.
Image figures come from `arm-none-eabi-size -A` (sections), the parts from the
symbol sizes of mem_layout.o (each symbol is sizeof() of one part, as the
target compiler lays it out).
"""
import argparse
import json
import subprocess

FLASH_BUDGET = 1024 * 1024      # STM32F4-class part: 1 MiB flash ...
RAM_BUDGET = 192 * 1024         # ... and 192 KiB RAM
CCM_BYTES = 64 * 1024           # an STM32F405's core-coupled RAM, where hyq_ctrl_t lives
FLASH_SECTIONS = (".text", ".ARM.exidx", ".data")    # .data's initial values live in flash
RAM_SECTIONS = (".data", ".bss", ".stack")


def sections(size_tool, elf):
    out = subprocess.run([size_tool, "-A", elf], check=True, capture_output=True, text=True).stdout
    sec = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sec[parts[0]] = int(parts[1])
    return sec


def layout(nm_tool, obj):
    out = subprocess.run([nm_tool, "-S", "--defined-only", obj], check=True, capture_output=True, text=True).stdout
    sizes = {}
    for line in out.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[3].startswith("hyq_mem_"):
            sizes[parts[3][len("hyq_mem_"):]] = int(parts[1], 16)
    return sizes


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--size", required=True)
    ap.add_argument("--nm", required=True)
    ap.add_argument("--cc", default="arm-none-eabi-gcc")
    ap.add_argument("--layout", required=True, help="mem_layout.o of the shipped build (int8 W_in)")
    ap.add_argument("--layout-wfloat", help="mem_layout.o built with -DELM_W_IN_FLOAT")
    ap.add_argument("--image", action="append", required=True, help="NAME=ELF")
    ap.add_argument("--flags", default="")
    a = ap.parse_args()

    parts = layout(a.nm, a.layout)
    n, m, pad = parts.pop("param_max_hidden_N"), parts.pop("param_max_taps_M"), parts.pop("param_hidden_pad")
    parts_float = None
    if a.layout_wfloat:
        parts_float = layout(a.nm, a.layout_wfloat)
        for k in ("param_max_hidden_N", "param_max_taps_M", "param_hidden_pad"):
            parts_float.pop(k)
    cc = subprocess.run([a.cc, "--version"], check=True, capture_output=True, text=True).stdout.splitlines()[0]
    report = {
        "target": "Cortex-M4F (-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard), newlib-nano, no heap",
        "compiler": cc,
        "cflags": a.flags,
        "N_hidden": n, "M_taps": m, "hidden_padded": pad,
        "budget": {"flash_bytes": FLASH_BUDGET, "ram_bytes": RAM_BUDGET},
        "images": {},
        "ram_parts_bytes": parts,
        "ram_parts_bytes_w_in_float": parts_float,
        "ctrl_state_fits_ccm_64k": parts["ctrl_total"] <= CCM_BYTES,
        "ram_parts_formula_bytes": {
            "elm_w_in": "int8: 1 * (4 M) * ceil(N / 16) * 16; float32 option: 4 * (4 M) * ceil(N / 16) * 16",
            "elm_w_in_qsum": "int8 only: 4 * ceil(N / 16) * 16   (per-unit sums of the integers)",
            "rls_u": "4 * N (N - 1) / 2   (unit upper triangle of P = U D U^T, packed by columns)",
            "rls_d": "4 * N",
            "rls_w": "4 * 16 N   (readout, 16 outputs)",
            "rls_gain": "4 * N",
            "elm_buffer": "4 * 2 * 4 M   (time buffer, mirrored for one contiguous window)",
            "elm_b_hidden + elm_h": "4 * N + 4 * N",
        },
    }
    ok = True
    for spec in a.image:
        name, elf = spec.split("=", 1)
        sec = sections(a.size, elf)
        flash = sum(sec.get(s, 0) for s in FLASH_SECTIONS)
        ram = sum(sec.get(s, 0) for s in RAM_SECTIONS)
        report["images"][name] = {
            "elf": elf,
            "sections": {s: sec[s] for s in (".text", ".ARM.exidx", ".data", ".bss", ".stack") if s in sec},
            "flash_bytes": flash, "ram_bytes": ram,
            "flash_share_of_budget": round(flash / FLASH_BUDGET, 4),
            "ram_share_of_budget": round(ram / RAM_BUDGET, 4),
            "within_budget": flash <= FLASH_BUDGET and ram <= RAM_BUDGET,
        }
        ok &= report["images"][name]["within_budget"]
    report["within_budget"] = ok
    print(json.dumps(report, indent=1))
    if not ok:
        raise SystemExit("firmware-arm: the image exceeds the 1 MiB / 192 KiB budget")


if __name__ == "__main__":
    main()
