# test/bench: whole-tick and whole-trial benchmarks (make bench).

$(BUILD)/bench_bin/bench_ctrl: test/bench/bench_ctrl.c $(BUILD)/libhyqfw.a
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $< -o $@ $(BUILD)/libhyqfw.a -lm

.PHONY: bench-ctrl bench-trial
bench-ctrl: $(BUILD)/bench_bin/bench_ctrl
	@mkdir -p $(BUILD)/bench
	$< > $(BUILD)/bench/ctrl.json
	@cat $(BUILD)/bench/ctrl.json

# A 180 s target trot and a full 180 s trial, as a user runs them, and the
# campaign's throughput (4 full trials on 2 workers).
bench-trial: hyq_ctrl $(VENV)/.ok
	@mkdir -p $(BUILD)/bench
	./hyq_ctrl --hal=ode --mode=target --duration=180 --seed=1 --out=$(BUILD)/bench/target --no-plots --quiet
	./hyq_ctrl --hal=ode --seed=1 --out=$(BUILD)/bench/trial --no-plots --quiet
	rm -rf $(BUILD)/bench/campaign
	$(PY) tools/campaign.py --stance=pse,rse --seeds=1-2 --jobs=2 --no-plots --out=$(BUILD)/bench/campaign > /dev/null
	$(PY) test/bench/trial_bench_json.py $(BUILD)/bench/target $(BUILD)/bench/trial $(BUILD)/bench/campaign > $(BUILD)/bench/trial.json
	@cat $(BUILD)/bench/trial.json
BENCH_RUNS += bench-ctrl bench-trial
