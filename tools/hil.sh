#!/bin/bash
# hil.sh - `make hil`: the hardware-in-the-loop test.  ./hyq_sim and ./hyq_ctrl
# run as two processes over a real SocketCAN vcan0 (directly when this kernel
# has one, otherwise inside the project's QEMU VM: tools/vcan_vm.sh), every
# frame is recorded with candump, the vcan pytest suite runs there too, and
# tools/hil_check.py compares the trial with --hal=vbus and --hal=ode.
# Env: HIL_DURATION (s of the target trot, default 20), HIL_OUT (build/hil/run),
#      VCAN_LAB (VM cache, build/vcan-vm), HIL_TIMEOUT (s, default 900).
set -euo pipefail
cd "$(dirname "$0")/.."
DUR=${HIL_DURATION:-20}
OUT=${HIL_OUT:-build/hil/run}
ARGS="--mode=target --duration=$DUR"
t0=$(date +%s)
rm -rf "$OUT"; mkdir -p "$OUT"

echo "hil: reference trials on the host (--hal=vbus, --hal=ode), $DUR s target trot"
./hyq_ctrl --hal=vbus:log="$OUT/vbus.log" $ARGS --out="$OUT/vbus" --no-plots --quiet
./hyq_ctrl --hal=ode $ARGS --out="$OUT/ode" --no-plots --quiet

JOB=$OUT/job.sh
cat > "$JOB" <<JOBEOF
export HIL_OUT='$OUT' HIL_ARGS='$ARGS' HIL_PYTEST=1 HIL_TIMEOUT='${HIL_TIMEOUT:-900}'
exec sh tools/hil_job.sh
JOBEOF
if python3 -c 'import socket,sys; s=socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW); s.bind(("vcan0",))' 2>/dev/null; then
    echo "hil: this kernel has vcan0: running here"
    VCAN_IN_VM=1 sh "$JOB"
else
    echo "hil: no SocketCAN in this kernel: booting the project's VM (tools/vcan_vm.sh)"
    tools/setup_deps.sh hil
    VCAN_LAB=${VCAN_LAB:-build/vcan-vm} VCAN_TIMEOUT=${HIL_TIMEOUT:-900} tools/vcan_vm.sh run . "$JOB"
fi
.venv/bin/python tools/hil_check.py "$OUT" --json "$OUT/hil.json"
.venv/bin/python tools/can_inspect.py "$OUT/candump.log" --check --json "$OUT/can_inspect.json" > "$OUT/can_inspect.txt"
head -2 "$OUT/can_inspect.txt"
echo "hil: done in $(( $(date +%s) - t0 )) s (report: $OUT/hil.json, traffic: $OUT/can_inspect.txt)"
