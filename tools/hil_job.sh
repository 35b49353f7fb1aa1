#!/bin/sh
# hil_job.sh - the two-process hardware-in-the-loop trial on a real vcan:
# ./hyq_sim and ./hyq_ctrl over IFACE, every frame recorded with candump.
# Run by tools/hil.sh, on the host if it has vcan, otherwise inside the
# project's VM (tools/vcan_vm.sh run).  Writes into $HIL_OUT:
#   candump.log  ctrl/ (summary.json, trial.lcmlog)  ctrl_stats.json  sim_stats.json  job.rc
# Usage: hil_job.sh   (env: HIL_OUT, HIL_IFACE=vcan0, HIL_ARGS="--mode=target --duration=180",
#                      HIL_TIMEOUT=600, HIL_PYTEST=1 to also run the vcan pytest suite)
set -u
OUT=${HIL_OUT:-build/hil}
IFACE=${HIL_IFACE:-vcan0}
ARGS=${HIL_ARGS:---mode=target --duration=180}
TMO=${HIL_TIMEOUT:-600}
SIM_ARGS=${HIL_SIM_ARGS:-}                 # world options, the same as in HIL_ARGS (seed, speed, ...)
mkdir -p "$OUT"
rm -f "$OUT/candump.log" "$OUT/job.rc"
LOG=/tmp/hil-candump.$$.log
candump -L "$IFACE" > "$LOG" &
DUMP=$!
sleep 0.3                                  # candump is listening before the first frame
# shellcheck disable=SC2086
timeout "$TMO" ./hyq_sim --bus=can:"$IFACE" $SIM_ARGS --stats="$OUT/sim_stats.json" --quiet &
SIM=$!
t0=$(date +%s.%N)
# shellcheck disable=SC2086
timeout "$TMO" ./hyq_ctrl --hal=can:"$IFACE",stats="$OUT/ctrl_stats.json"${HIL_HAL_OPTS:-} $ARGS --out="$OUT/ctrl" --no-plots --quiet
CRC=$?
wait $SIM; SRC=$?
t1=$(date +%s.%N)
sleep 0.3                                  # let candump drain its socket
kill $DUMP 2>/dev/null; wait $DUMP 2>/dev/null
cp "$LOG" "$OUT/candump.log"; rm -f "$LOG"
echo "hil_job: hyq_ctrl rc=$CRC, hyq_sim rc=$SRC, trial wall $(awk "BEGIN{printf \"%.1f\", $t1-$t0}") s, $(wc -l < "$OUT/candump.log") frames"
RC=0
[ $CRC = 0 ] && [ $SRC = 0 ] || RC=1
if [ "${HIL_PYTEST:-0}" = 1 ] && [ $RC = 0 ]; then
  .venv/bin/python -m pytest -q -p no:cacheprovider test/py/test_can_vcan.py || RC=1
fi
echo $RC > "$OUT/job.rc"
exit $RC
