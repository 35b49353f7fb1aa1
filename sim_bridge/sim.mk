# sim_bridge/sim.mk - simulator benchmark (make bench-sim; part of make bench).
# The bench program lives in test/sim/ but outside the test_* pattern.

$(BUILD)/bench_bin/bench_sim: test/sim/bench_sim.c $(BUILD)/libhyqsim.a sim_bridge/hyq_sim.h
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $< -o $@ $(BUILD)/libhyqsim.a $(SIM_LIBS)

.PHONY: bench-sim
bench-sim: $(BUILD)/bench_bin/bench_sim
	@mkdir -p $(BUILD)/bench
	$< $(URDF) $(BUILD)/bench/sim.json
	@cat $(BUILD)/bench/sim.json
BENCH_RUNS += bench-sim
