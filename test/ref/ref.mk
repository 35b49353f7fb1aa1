# test/ref: the Eigen (double) reference of the firmware ELM + RLS, the test
# comparing the two, and the ELM benchmark.  Appends to EXTRA_TESTS,
# TEST_RUNS and BENCH_RUNS (see the top-level Makefile).

REF_DIR := $(BUILD)/test/ref
$(REF_DIR)/%.o: test/ref/%.cpp test/ref/elm_ref.hpp test/c/elm_test_synth.h $(wildcard firmware/*.h)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -Itest/c -c $< -o $@

$(REF_DIR)/test_elm_ref: $(REF_DIR)/test_elm_ref.o $(REF_DIR)/elm_ref.o $(BUILD)/libhyqfw.a
	$(CXX) $^ -o $@ -lm
$(REF_DIR)/bench_elm: $(REF_DIR)/bench_elm.o $(REF_DIR)/elm_ref.o $(BUILD)/libhyqfw.a
	$(CXX) $^ -o $@ -lm

EXTRA_TESTS += $(REF_DIR)/test_elm_ref
TEST_RUNS   += $(REF_DIR)/test_elm_ref

# One run measures all three implementations; only elm.json lands in build/bench/.
.PHONY: bench-elm
bench-elm: $(REF_DIR)/bench_elm $(VENV)/.ok
	@mkdir -p $(BUILD)/bench
	$(REF_DIR)/bench_elm > $(REF_DIR)/bench_elm_c.json
	$(PY) test/ref/bench_elm_numpy.py $(REF_DIR)/bench_elm_c.json > $(BUILD)/bench/elm.json.tmp
	@mv $(BUILD)/bench/elm.json.tmp $(BUILD)/bench/elm.json
	@cat $(BUILD)/bench/elm.json
BENCH_RUNS += bench-elm
