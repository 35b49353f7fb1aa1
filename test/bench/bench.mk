# test/bench/bench.mk - BENCH_TARGETS: every benchmark (make bench); each writes
# one JSON object into build/bench/, merged into build/bench.json.  Timing
# lives here, never in a test's pass/fail.  Each object gets the host (CPU
# model, vector extensions, machine kind: test/bench/bench_host.py) beside
# its figures, and is printed so.
BENCH_SHOW := python3 test/bench/bench_host.py stamp
## Benchmarks (timing lives here, never in a test's pass/fail; measured on the shared machine)
##   make bench         every bench-* below, from scratch: one build/bench.json with the
##                      machine (CPU model, load before/after)                   ~5 min
##   make bench-ctrl    the tick on the host against its floor: default build, portable build
##                      for the baseline ISA and for this machine                ~30 s
##   make bench-ctrl-icount  instructions per tick kind on the host (callgrind)
##   make bench-trial   a 180 s target trot, a full trial (time shares), the 12-trial campaign,
##                      the campaign on Dask with 1 and 2 workers                 ~1.5 min
##   make bench-sweep   a 1,000-trial delay sweep forked from shared prefixes: trials/h on the
##                      local pool and on Dask (2 workers)                     ~4 min idle
##   make bench-fork    campaign --fork vs whole trials, the registered delay levels  ~6 min idle
##   make bench-sim     the simulator alone (180 s of standing)                ~15 s
##   make bench-elm     the ELM: firmware vs Eigen vs numpy                    ~15 s
##   make bench-can     what the bus costs per trial, the bus-load budget      ~30 s
##   make bench-arm     instructions and modelled cycles per tick on the M4 (qemu) ~2.5 min
##   make bench-can-frame  a bus frame on the host, plain and authenticated
##   make bench-can-arm    the bus's frame path and AES-CMAC on the M4 (qemu)

# The floor the tick is held against (test/bench/bench_floor.h): plain C at
# -O3 -march=native, contraction allowed -- what the compiler makes of it on
# this machine, whatever the firmware's own flags; and the same at the ISA's
# baseline (x86-64: SSE2), the floor of the portable build.
FLOOR_CFLAGS := -O3 -march=native -ffp-contract=fast
FLOOR_BASE_CFLAGS := -O3 -ffp-contract=fast -DFLOOR_BASE
$(BUILD)/bench_bin/bench_floor.o: test/bench/bench_floor.c | $(FW_GEN_HDR)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(FLOOR_CFLAGS) $(FW_INC) $(DEPFLAGS) -c $< -o $@
$(BUILD)/bench_bin/bench_floor_base.o: test/bench/bench_floor.c | $(FW_GEN_HDR)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(FLOOR_BASE_CFLAGS) $(FW_INC) $(DEPFLAGS) -c $< -o $@
$(BUILD)/bench_bin/bench_cpu.o: test/bench/bench_cpu.c
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(BUILD)/bench_bin/bench_ctrl: test/bench/bench_ctrl.c $(BUILD)/bench_bin/bench_floor.o \
                               $(BUILD)/bench_bin/bench_floor_base.o $(BUILD)/bench_bin/bench_cpu.o \
                               $(BUILD)/libhyqfw.a
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(FW_INC) $(DEPFLAGS) $< -o $@ $(filter %.o %.a,$^) -lm

# The portable build (docs/network.md §5): the firmware with
# -DHYQ_PORTABLE_ONLY and otherwise the default flags (-O2, baseline x86-64:
# SSE2), in its own build directory.
PORTABLE_BUILD := $(BUILD)/portable
$(PORTABLE_BUILD)/bench_bin/bench_ctrl: FORCE_PORTABLE
	@$(MAKE) --no-print-directory BUILD=$(PORTABLE_BUILD) PORTABLE=1 $@
.PHONY: FORCE_PORTABLE
# The same portable C built for this machine (-march=native, as the floor is):
# plain C against plain C with the same vector width, the like-for-like
# reading of "the portable build within 1.5x of the floor" (docs/network.md
# §5).  Its baseline floor is then native too, so only vs_floor is kept.
PORTABLE_NATIVE_BUILD := $(BUILD)/portable-native
$(PORTABLE_NATIVE_BUILD)/bench_bin/bench_ctrl: FORCE_PORTABLE
	@$(MAKE) --no-print-directory BUILD=$(PORTABLE_NATIVE_BUILD) PORTABLE=1 OPT="$(OPT) -march=native" $@

.PHONY: bench-ctrl bench-ctrl-icount bench-trial
# Wall time of the tick kinds and of their floor, interleaved in one process,
# and the cost against the network's size (test/bench/bench_ctrl.c); then
# the tick kinds and the floor in the portable build.
bench-ctrl: $(BUILD)/bench_bin/bench_ctrl $(PORTABLE_BUILD)/bench_bin/bench_ctrl \
            $(PORTABLE_NATIVE_BUILD)/bench_bin/bench_ctrl
	@mkdir -p $(BUILD)/bench
	$< > $(BUILD)/bench/ctrl.json
	@$(BENCH_SHOW) $(BUILD)/bench/ctrl.json
	$(PORTABLE_BUILD)/bench_bin/bench_ctrl --ticks-only | \
	    python3 -c 'import json, sys; print(json.dumps({"portable_build": json.load(sys.stdin)}, indent=2))' \
	    > $(BUILD)/bench/ctrl_portable.json
	@$(BENCH_SHOW) $(BUILD)/bench/ctrl_portable.json
	$(PORTABLE_NATIVE_BUILD)/bench_bin/bench_ctrl --ticks-only | \
	    python3 -c 'import json, sys; d = json.load(sys.stdin); print(json.dumps({"portable_build_native": {k: v for k, v in d.items() if "floor_base" not in k}}, indent=2))' \
	    > $(BUILD)/bench/ctrl_portable_native.json
	@$(BENCH_SHOW) $(BUILD)/bench/ctrl_portable_native.json
# Instructions per tick kind (callgrind; repeatable on a loaded machine).
bench-ctrl-icount: $(BUILD)/bench_bin/bench_ctrl
	@mkdir -p $(BUILD)/bench
	python3 test/bench/ctrl_icount.py $< > $(BUILD)/bench/ctrl_icount.json
	@$(BENCH_SHOW) $(BUILD)/bench/ctrl_icount.json

# A 180 s target trot and a full 180 s trial, as a user runs them (their
# summary.json: wall and CPU real-time factors, the loop's time shares; the
# trial three times, its speed the least CPU time of the three), the
# 12-trial campaign on the local pool (2 jobs), and the campaign on Dask with a
# real scheduler and 1, then 2 worker processes (test/bench/bench_dask.py).
bench-trial: hyq_ctrl $(VENV)/.ok
	@mkdir -p $(BUILD)/bench
	./hyq_ctrl --hal=ode --mode=target --duration=180 --seed=1 --out=$(BUILD)/bench/target --no-plots --quiet
	@set -e; for k in 1 2 3; do ./hyq_ctrl --hal=ode --seed=1 --out=$(BUILD)/bench/trial$$k --no-plots --quiet; done
	rm -rf $(BUILD)/bench/campaign $(BUILD)/bench/dask
	$(PY) -m hyqtools.campaign --stance=pse,rse --seeds=1-6 --jobs=2 --out=$(BUILD)/bench/campaign > /dev/null
	$(PY) test/bench/bench_dask.py $(BUILD)/bench/dask 1-4 > $(BUILD)/bench/dask.json.tmp
	$(PY) test/bench/trial_bench_json.py $(BUILD)/bench/target $(BUILD)/bench/trial1,$(BUILD)/bench/trial2,$(BUILD)/bench/trial3 $(BUILD)/bench/campaign \
	    $(BUILD)/bench/dask.json.tmp > $(BUILD)/bench/trial.json
	@rm -f $(BUILD)/bench/dask.json.tmp
	@$(BENCH_SHOW) $(BUILD)/bench/trial.json
BENCH_TARGETS := bench-ctrl bench-ctrl-icount bench-trial

# ---- a 1,000-trial dose-response sweep forked from shared prefixes (the delay's length at 50
# levels, both arms, 10 seeds), on the local pool and on Dask (LocalCluster, 2 workers):
# trials per hour counted as full 180 s trials (test/bench/bench_sweep.py).  SWEEP_SEEDS and
# SWEEP_DELAYS make it smaller (say so beside the figure).
SWEEP_SEEDS ?= 1-10
SWEEP_DELAYS ?= 0-49
.PHONY: bench-sweep
bench-sweep: hyq_ctrl $(VENV)/.ok
	@mkdir -p $(BUILD)/bench
	$(PY) test/bench/bench_sweep.py $(BUILD)/bench/sweep $(SWEEP_SEEDS) $(SWEEP_DELAYS) > $(BUILD)/bench/sweep.json.tmp
	@mv $(BUILD)/bench/sweep.json.tmp $(BUILD)/bench/sweep.json
	@rm -rf $(BUILD)/bench/sweep
	@$(BENCH_SHOW) $(BUILD)/bench/sweep.json
BENCH_TARGETS += bench-sweep

# ---- campaign --fork against whole trials on the registered design's delay dose-response (both
# arms, delays 0,10,20,40, FORK_SEEDS), both ways in one run (test/bench/bench_fork.py)
FORK_SEEDS ?= 1001-1020
.PHONY: bench-fork
bench-fork: hyq_ctrl $(VENV)/.ok
	@mkdir -p $(BUILD)/bench
	$(PY) test/bench/bench_fork.py $(BUILD)/bench/fork $(FORK_SEEDS) > $(BUILD)/bench/fork.json.tmp
	@mv $(BUILD)/bench/fork.json.tmp $(BUILD)/bench/fork.json
	@rm -rf $(BUILD)/bench/fork
	@$(BENCH_SHOW) $(BUILD)/bench/fork.json
BENCH_TARGETS += bench-fork

# ---- the simulator alone: 180 s of PD standing
$(BUILD)/bench_bin/bench_sim: test/bench/bench_sim.c $(BUILD)/libhyqsim.a $(BUILD)/libhyqfw.a
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(SIM_INC) $(DEPFLAGS) $< -o $@ $(BUILD)/libhyqsim.a $(BUILD)/libhyqfw.a $(SIM_LIBS)

.PHONY: bench-sim
bench-sim: $(BUILD)/bench_bin/bench_sim
	@mkdir -p $(BUILD)/bench
	$< $(URDF) $(BUILD)/bench/sim.json
	@$(BENCH_SHOW) $(BUILD)/bench/sim.json
BENCH_TARGETS += bench-sim

# ---- the ELM: firmware, the Eigen reference (test/ref/) and numpy
$(BUILD)/bench_bin/bench_elm.o: test/bench/bench_elm.cpp | $(FW_GEN_HDR)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) $(FW_INC) -Itest/ref -Itest/c $(DEPFLAGS) -c $< -o $@
$(BUILD)/bench_bin/bench_elm: $(BUILD)/bench_bin/bench_elm.o $(REF_DIR)/elm_ref.o $(BUILD)/libhyqfw.a
	$(CXX) $^ -o $@ -lm

# One run measures all three implementations; only elm.json lands in build/bench/.
.PHONY: bench-elm
bench-elm: $(BUILD)/bench_bin/bench_elm $(VENV)/.ok
	@mkdir -p $(BUILD)/bench
	$(BUILD)/bench_bin/bench_elm > $(BUILD)/bench_bin/bench_elm_c.json
	$(PY) test/bench/bench_elm_numpy.py $(BUILD)/bench_bin/bench_elm_c.json > $(BUILD)/bench/elm.json.tmp
	@mv $(BUILD)/bench/elm.json.tmp $(BUILD)/bench/elm.json
	@$(BENCH_SHOW) $(BUILD)/bench/elm.json
BENCH_TARGETS += bench-elm

# ---- the bus: what the codec costs per trial, the bus-load budget
.PHONY: bench-can
bench-can: hyq_ctrl $(VENV)/.ok
	@mkdir -p $(BUILD)/bench
	$(PY) test/bench/bench_can.py > $(BUILD)/bench/can.json
	@$(BENCH_SHOW) $(BUILD)/bench/can.json
BENCH_TARGETS += bench-can

# ---- the Cortex-M4F image (built by firmware/arm.mk): instructions per tick
# on the emulated M4 (-icount shift=0: 1 ns per instruction, counted by the
# image's SysTick), every tick of the recorded trial; then modelled cycles from an execution trace of a few ticks of each
# kind (test/bench/arm/cycle_model.py).
ARM_QEMU_RUN = timeout 600 $(ARM_QEMU) -M mps2-an386 -nographic -monitor none -serial none -icount shift=0
ARM_CYCLE_TICKS := 12
bench-arm: $(patsubst %,$(ARM_DIR)/%/hyq_replay.elf,$(ARM_VARIANTS)) \
           $(ARM_DIR)/trial_seq.bin $(VENV)/.ok
	@mkdir -p $(BUILD)/bench $(ARM_DIR)/bench
	@set -e; for v in $(ARM_VARIANTS); do for m in trial target; do \
	    $(ARM_QEMU_RUN) -semihosting-config enable=on,target=native,arg=hyq_replay,arg=$(ARM_DIR)/trial_seq.bin,arg=$(ARM_DIR)/bench/$$v-$$m.bin$$( [ $$m = target ] && echo ,arg=target ) \
	      -kernel $(ARM_DIR)/$$v/hyq_replay.elf 2>/dev/null; done; done
	@set -e; b=$(ARM_DIR)/bench; \
	python3 test/bench/arm/short_seq.py $(ARM_DIR)/trial_seq.bin $$b/seq-train.bin train $(ARM_CYCLE_TICKS); \
	python3 test/bench/arm/short_seq.py $(ARM_DIR)/trial_seq.bin $$b/seq-predict.bin predict $(ARM_CYCLE_TICKS); \
	for v in $(ARM_VARIANTS); do for k in train predict target; do \
	    seq=$$b/seq-$$k.bin; extra=""; skip=1; [ $$k = train ] || skip=41; \
	    [ $$k = target ] && seq=$$b/seq-predict.bin && extra=,arg=target; \
	    $(ARM_QEMU_RUN) -d in_asm,exec,nochain -D $$b/trace.log \
	      -semihosting-config enable=on,target=native,arg=hyq_replay,arg=$$seq,arg=$$b/short.bin$$extra \
	      -kernel $(ARM_DIR)/$$v/hyq_replay.elf 2>/dev/null; \
	    python3 test/bench/arm/cycle_model.py $$b/trace.log --skip $$skip > $$b/cycles-$$v-$$k.json; rm -f $$b/trace.log; \
	done; done
	$(PY) test/bench/arm/icount_summary.py $(ARM_DIR)/bench > $(BUILD)/bench/firmware_arm.json
	@$(BENCH_SHOW) $(BUILD)/bench/firmware_arm.json
.PHONY: bench-arm
BENCH_TARGETS += bench-arm

# ---- the bus in real time over the vcan (the simulator paced at the control
# rate of the wall clock): rate, jitter, round trip, deadline misses --
# measured, not judged (tools/hil.sh with HIL_BENCH=1).
.PHONY: bench-hil
bench-hil: sim
	@mkdir -p $(BUILD)/bench
	HIL_BENCH=1 HIL_OUT=$(BUILD)/hil/bench tools/hil.sh
	@cp $(BUILD)/hil/bench/hil_bench.json $(BUILD)/bench/hil.json
	@$(BENCH_SHOW) $(BUILD)/bench/hil.json
BENCH_TARGETS += bench-hil

# ---- a bus frame on the host, plain and authenticated (--bus-auth): wall
# clock (best of 5 interleaved rounds) and, with valgrind, instructions.
BENCH_CAN_FRAME_SRCS := test/bench/can/bench_can_frame.c test/bench/can/can_bench_core.c
$(BUILD)/bench_bin/bench_can_frame: $(BENCH_CAN_FRAME_SRCS) $(CAN_FW_OBJS) $(BUILD)/hal/can/can_auth.o $(BUILD)/libhyqfw.a
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(HAL_INC) -Itest/bench/can $(DEPFLAGS) $(BENCH_CAN_FRAME_SRCS) -o $@ $(CAN_FW_OBJS) \
	    $(BUILD)/hal/can/can_auth.o $(BUILD)/libhyqfw.a -lcrypto -lm
.PHONY: bench-can-frame
bench-can-frame: $(BUILD)/bench_bin/bench_can_frame
	@mkdir -p $(BUILD)/bench
	$< 20000 > $(BUILD)/bench/can_frame.json
	@set -e; if command -v valgrind >/dev/null; then for v in plain openssl firmware; do \
	    valgrind --tool=callgrind --callgrind-out-file=$(BUILD)/bench_bin/cg.$$v.out $< 2000 $$v >/dev/null 2>&1; \
	done; python3 test/bench/can/bench_can_callgrind.py $(BUILD)/bench_bin 2000 $(BUILD)/bench/can_frame.json; fi
	@$(BENCH_SHOW) $(BUILD)/bench/can_frame.json
BENCH_TARGETS += bench-can-frame

# ---- what --bus-auth costs on the Cortex-M4F (docs/can_protocol.md): the
# bus's frame path (codec, E2E, freshness, the firmware's AES-CMAC) built for
# the target and run under qemu -icount; instructions per tick and per CMAC,
# and modelled cycles from an execution trace (test/bench/arm/cycle_model.py).
ARM_CAN_DIR   := $(ARM_DIR)/can
ARM_CAN_FLAGS := $(ARM_CFLAGS) $(CAN_FW_INC) -Ihal -Ifirmware/target -Itest/bench/can
ARM_CAN_SRCS  := hal/can/hyq_can_map.c hal/can/can_e2e.c hal/can/can_auth_fw.c test/bench/can/can_bench_core.c \
                 test/bench/can/bench_can_arm.c
ARM_CAN_OBJS  := $(patsubst %.c,$(ARM_CAN_DIR)/%.o,$(notdir $(ARM_CAN_SRCS))) $(ARM_CAN_DIR)/hyq_can.o
$(ARM_CAN_DIR)/%.o: hal/can/%.c | $(CAN_GEN)/.ok $(FW_GEN_HDR) $(BUILD)/.arm-deps-ok
	@mkdir -p $(dir $@)
	$(ARM_CC) $(ARM_CAN_FLAGS) $(DEPFLAGS) -c $< -o $@
$(ARM_CAN_DIR)/%.o: test/bench/can/%.c | $(CAN_GEN)/.ok $(FW_GEN_HDR) $(BUILD)/.arm-deps-ok
	@mkdir -p $(dir $@)
	$(ARM_CC) $(ARM_CAN_FLAGS) $(DEPFLAGS) -c $< -o $@
$(ARM_CAN_DIR)/hyq_can.o: $(CAN_GEN)/.ok | $(BUILD)/.arm-deps-ok
	@mkdir -p $(dir $@)
	$(ARM_CC) $(ARM_CAN_FLAGS) -Wno-double-promotion -c $(CAN_GEN)/hyq_can.c -o $@
$(ARM_DIR)/bench_can.elf: $(ARM_CAN_OBJS) $(ARM_DIR)/std/fw/aes128_cmac.o \
                          $(patsubst %,$(ARM_DIR)/std/tgt/%.o,startup_m4 semihost insn_counter) $(ARM_LD)
	$(ARM_CC) $(ARM_LDFLAGS) -o $@ $(filter %.o,$^) $(ARM_LIBS)

.PHONY: bench-can-arm
bench-can-arm: $(ARM_DIR)/bench_can.elf $(VENV)/.ok
	@mkdir -p $(BUILD)/bench $(ARM_CAN_DIR)/run
	@set -e; for m in plain auth cmac session; do \
	    $(ARM_QEMU_RUN) -semihosting-config enable=on,target=native,arg=bench_can,arg=$$m -kernel $< \
	        > $(ARM_CAN_DIR)/run/$$m.txt 2>&1; \
	    $(ARM_QEMU_RUN) -d in_asm,exec,nochain -D $(ARM_CAN_DIR)/run/trace.log \
	        -semihosting-config enable=on,target=native,arg=bench_can,arg=$$m -kernel $< >/dev/null 2>&1; \
	    python3 test/bench/arm/cycle_model.py $(ARM_CAN_DIR)/run/trace.log --skip 1 > $(ARM_CAN_DIR)/run/$$m-cycles.json; \
	    rm -f $(ARM_CAN_DIR)/run/trace.log; done
	python3 test/bench/can/bench_can_arm.py $(ARM_CAN_DIR)/run > $(BUILD)/bench/can_arm.json
	@$(BENCH_SHOW) $(BUILD)/bench/can_arm.json
BENCH_TARGETS += bench-can-arm
