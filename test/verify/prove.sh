#!/bin/bash
# prove.sh - Frama-C on the firmware (make prove; docs/verification.md, "Run-time errors and proofs").
#
#   test/verify/prove.sh [--wp-only] [--eva-only] [OUTDIR]     (default OUTDIR: build/prove)
#
# WP: the ACSL contracts next to the small pure functions (tap_buffer.c,
#     delay_line.c's step, minmax_scaler.c, hal/can/can_e2e.c's CRC,
#     hal/can/hyq_can_map.c's MAC compare), with the run-time-error guards
#     (-wp-rte), proved by Z3 and CVC4 (Debian 12 has no Alt-Ergo).
# EVA: hyq_ctrl_step and everything it calls, from test/verify/eva_tick.c
#     (the trial's configuration, sensors in the HAL's domain, every tick),
#     with test/verify/eva_libm.c (fmaxf, fminf, lroundf, which Frama-C's
#     libc leaves unspecified, as C11 Annex F defines them).
# Floats follow IEEE 754 (C11 Annex F): infinities and NaNs are values the
# firmware handles (empty scaler ranges, the finite checks of safety.c), not
# undefined behaviour, so -warn-special-float none; float->int conversions
# out of range, out-of-bounds accesses, integer overflow, division by zero,
# uninitialised reads and invalid pointers remain alarms.
# Exit 1 if a goal is not proved or EVA emits an alarm not listed as
# explained in test/verify/eva_alarms.txt; 2 on a bad argument.
set -euo pipefail
cd "$(dirname "$0")/../.."
wp=1 eva=1 out=build/prove
for a in "$@"; do
    case "$a" in
        --wp-only) eva=0 ;;
        --eva-only) wp=0 ;;
        -h|--help) sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
        -*) echo "prove.sh: unknown option '$a'" >&2; exit 2 ;;
        *) out=$a ;;
    esac
done
command -v frama-c >/dev/null || { echo "prove.sh: frama-c missing: tools/setup_deps.sh test installs it" >&2; exit 2; }
mkdir -p "$out"
# why3's prover list in the build, not in $HOME.
export WHY3CONFIG=$PWD/$out/why3.conf
[ -s "$WHY3CONFIG" ] || why3 config detect > "$out/why3-detect.log" 2>&1
FW_CPP="-Ifirmware -Ibuild/gen/firmware"
CAN_CPP="-Ihal/can -Ibuild/gen -Ihal -Itools/common -Isim_bridge $FW_CPP"
WP_OPTS=(-wp -wp-rte -warn-special-float none -wp-prover z3,cvc4 -wp-timeout 30 -wp-par 2 -wp-split)
# EVA's precision: every loop of up to 100 iterations unrolled (the joints,
# legs and outputs, the network's 80 units and taps: the arrays they fill are
# then known initialised), a function's states kept apart by their return
# value and the callers' slevel keeping them so (hyq_ctrl_init's success path
# is not joined with its early returns), and slevel in the loops whose bound
# is a field rather than a constant (the scaler's channels, the readout's
# outputs, the int8 kernel's taps * 4 inputs), which it then unrolls too.
# The tick loop itself is widened.
EVA_OPTS=(-eva-auto-loop-unroll 100 -eva-split-return full
          -eva-slevel-function hyq_ctrl_init:20,elm_init:20,main:12,forward_int8_unit:400,predict_cloned:20,minmax_transform:20,minmax_fit:20,minmax_inverse:20,tap_buffer_push:8)
rc=0
t0=$(date +%s)

wp_unit() {  # wp_unit NAME CPPFLAGS FILE [frama-c options...]
    local name=$1 cpp=$2 file=$3; shift 3
    echo "prove: WP $name ($file)"
    frama-c -c11 -cpp-extra-args="$cpp" "$file" "${WP_OPTS[@]}" "$@" > "$out/wp-$name.log" 2>&1 || true
    local line
    line=$(grep -E '^\[wp\] Proved goals:' "$out/wp-$name.log" || echo "[wp] Proved goals: 0 / ?")
    echo "prove:   $name: ${line#\[wp\] Proved goals: }"
    if ! echo "$line" | awk '{ exit !($4 == $6) }'; then
        grep -E '^\[wp\] (\[(Failed|Timeout|Unknown)\] Goal|\[[^]]*\] Goal .*: (Failed|Timeout|Unknown))' "$out/wp-$name.log" \
            | sed 's/^\[wp\] /prove:   not proved: /' || true
        rc=1
    fi
}

if [ $wp = 1 ]; then
    wp_unit tap_buffer "$FW_CPP" firmware/tap_buffer.c
    wp_unit delay_line "$FW_CPP" firmware/delay_line.c -wp-fct delay_line_step
    wp_unit minmax_scaler "$FW_CPP" firmware/minmax_scaler.c -wp-fct minmax_fit,minmax_transform,minmax_inverse
    wp_unit crc8 "$CAN_CPP" hal/can/can_e2e.c -wp-fct hyq_crc8_autosar_update
    wp_unit mac_equal "$CAN_CPP" hal/can/hyq_can_map.c -wp-fct mac_equal
fi

if [ $eva = 1 ]; then
    echo "prove: EVA of hyq_ctrl_step (test/verify/eva_tick.c; a few minutes)"
    frama-c -c11 -cpp-extra-args="$FW_CPP -DHYQ_PORTABLE_ONLY -U__x86_64__" \
        firmware/*.c test/verify/eva_tick.c test/verify/eva_libm.c \
        -eva -eva-no-show-progress -warn-special-float none "${EVA_OPTS[@]}" -report \
        > "$out/eva.log" 2>&1 || { tail -5 "$out/eva.log" >&2; echo "prove: frama-c failed (log: $out/eva.log)" >&2; exit 1; }
    python3 test/verify/eva_alarms.py "$out/eva.log" test/verify/eva_alarms.txt || rc=1
fi
dt=$(( $(date +%s) - t0 ))
echo "prove: $([ $rc = 0 ] && echo passed || echo FAILED) in $((dt / 60)) min $((dt % 60)) s (logs: $out)"
exit $rc
