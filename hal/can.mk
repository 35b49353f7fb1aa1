# hal/can.mk - the CAN field bus: protocol codec generated from the DBC,
# E2E layer, transports, the vbus/can HAL backends, ./hyq_sim, tests, `make hil`.
#
#   build/gen/can/hyq_can.[ch]     cantools generate_c_source (pack/unpack, scales)
#   build/gen/can/hyq_can_meta.h   hal/can/gen_can_meta.py (data IDs, limits, table)
#   build/libhyqcan.a              the firmware-usable part (codec + E2E + map), heap-free

CAN_DBC  := hal/can/hyq.dbc
CAN_GEN  := $(GEN)/can
CAN_HDRS := $(wildcard hal/can/*.h)

$(CAN_GEN)/.ok: $(CAN_DBC) hal/can/gen_can_meta.py $(VENV)/.ok
	@mkdir -p $(CAN_GEN)
	$(PY) -m cantools generate_c_source --use-float --use-round --database-name hyq_can -o $(CAN_GEN) $(CAN_DBC) >/dev/null
	$(PY) hal/can/gen_can_meta.py $(CAN_DBC) $(CAN_GEN)/hyq_can_meta.h
	@touch $@

# Firmware-usable: compiled with the firmware's flags.
CAN_FW_OBJS := $(BUILD)/can/hyq_can.o $(BUILD)/hal/can/can_e2e.o $(BUILD)/hal/can/hyq_can_map.o
# -Wno-double-promotion for this generated file only: even with --use-float,
# cantools (no option changes it) passes roundf() results to its helper
# cantools_*_from_double(double); float -> double is exact, and clang (not gcc)
# flags the call.  Our own code keeps the warning.
$(BUILD)/can/hyq_can.o: $(CAN_GEN)/.ok
	@mkdir -p $(dir $@)
	$(CC) $(FW_CFLAGS) -Wno-double-promotion -c $(CAN_GEN)/hyq_can.c -o $@
$(BUILD)/hal/can/can_e2e.o $(BUILD)/hal/can/hyq_can_map.o: $(BUILD)/hal/can/%.o: hal/can/%.c $(CAN_GEN)/.ok $(CAN_HDRS) firmware/hyq_types.h
	@mkdir -p $(dir $@)
	$(CC) $(FW_CFLAGS) -c $< -o $@
$(BUILD)/libhyqcan.a: $(CAN_FW_OBJS)
	@rm -f $@
	ar rcs $@ $^
	@if nm $@ | grep -E ' U (malloc|calloc|realloc|free|aligned_alloc|posix_memalign)$$'; then \
	    echo "error: the CAN codec references the heap" >&2; rm -f $@; exit 1; fi

# Host side: transports and the simulated nodes.
CAN_HOST_OBJS := $(BUILD)/hal/can/can_socketcan.o $(BUILD)/hal/can/can_vbus.o $(BUILD)/hal/can/can_frame_faults.o \
                 $(BUILD)/hal/can/can_stats.o
$(CAN_HOST_OBJS): $(BUILD)/hal/can/%.o: hal/can/%.c $(CAN_GEN)/.ok $(CAN_HDRS) $(GENERATED) hal/hal.h hal/hal_fault.h sim_bridge/hyq_sim.h
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -c $< -o $@
# The simulated robot's bus nodes (sim_bridge/bus/): they speak the same codec.
SIM_BUS_OBJS := $(BUILD)/sim_bridge/bus/can_sim_nodes.o
$(SIM_BUS_OBJS): $(BUILD)/sim_bridge/bus/%.o: sim_bridge/bus/%.c $(CAN_GEN)/.ok $(CAN_HDRS) $(GENERATED) $(wildcard sim_bridge/bus/*.h) hal/hal.h sim_bridge/hyq_sim.h
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -c $< -o $@
CAN_OBJS := $(CAN_FW_OBJS) $(CAN_HOST_OBJS) $(SIM_BUS_OBJS)

# The HAL backends in hal/ are built by the top-level rule; they need the codec.
$(BUILD)/hal/hal_can.o: $(CAN_GEN)/.ok $(CAN_HDRS)
HAL_OBJS += $(CAN_OBJS)
hyq_ctrl: $(CAN_OBJS)

# ./hyq_sim: the ODE HyQ behind the bus.
HYQ_SIM_OBJS := $(patsubst %.c,$(BUILD)/%.o,$(wildcard tools/hyq_sim/*.c))
$(HYQ_SIM_OBJS): $(BUILD)/tools/hyq_sim/%.o: tools/hyq_sim/%.c $(CAN_GEN)/.ok $(CAN_HDRS) $(GENERATED) $(wildcard tools/hyq_sim/*.h tools/common/*.h sim_bridge/*.h sim_bridge/bus/*.h) hal/hal.h hal/hal_fault.h
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -c $< -o $@
HYQ_SIM_DEPS := $(HYQ_SIM_OBJS) $(patsubst %,$(BUILD)/tools/common/%.o,cli json_out program progress world_cli) \
                $(BUILD)/hal/hal_registry.o $(BUILD)/hal/hal_ode.o $(BUILD)/hal/hal_can.o $(BUILD)/hal/hal_fault.o $(CAN_OBJS)
hyq_sim: $(HYQ_SIM_DEPS) $(BUILD)/libhyqfw.a $(BUILD)/libhyqsim.a
	$(CXX) $(LDFLAGS) -o $@ $(HYQ_SIM_DEPS) $(BUILD)/libhyqfw.a $(BUILD)/libhyqsim.a $(SIM_LIBS) -lm
PROGRAMS += hyq_sim

# ---- tests: test/c/test_can_*.c are CMocka tests of the bus; this rule (a
# shorter stem than the top-level one) links them with the codec, transports
# and the in-process simulator.  The top-level test-c runs them.
CAN_TEST_LINK := $(CAN_OBJS) $(BUILD)/tools/common/json_out.o $(BUILD)/hal/hal_registry.o $(BUILD)/hal/hal_ode.o $(BUILD)/hal/hal_can.o $(BUILD)/hal/hal_fault.o
$(BUILD)/test/test_can_%: test/c/test_can_%.c $(CAN_TEST_LINK) $(BUILD)/libhyqfw.a $(BUILD)/libhyqsim.a $(CAN_HDRS)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -c $< -o $@.o
	$(CXX) $(LDFLAGS) $@.o -o $@ $(CAN_TEST_LINK) $(BUILD)/libhyqfw.a $(BUILD)/libhyqsim.a $(SIM_LIBS) -lcmocka -lm
EXTRA_TESTS += $(BUILD)/libhyqcan.a

# ---- hardware in the loop: two processes over a real vcan (in a VM when the
# kernel has no CAN).  See docs/hil.md.
# make test runs it as one of its groups (Makefile TEST_GROUPS).
.PHONY: hil
hil: sim
	tools/hil.sh
