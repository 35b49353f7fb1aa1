# test/ref: the Eigen (double) reference of the firmware ELM + RLS and the test
# comparing the two (the ELM benchmark, which also uses the reference, is in
# test/bench/).  Appends to EXTRA_TESTS and TEST_RUNS (see the top-level Makefile).

REF_DIR := $(BUILD)/test/ref
$(REF_DIR)/%.o: test/ref/%.cpp test/ref/elm_ref.hpp test/c/elm_test_synth.h $(wildcard firmware/*.h)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) -Itest/c -c $< -o $@

$(REF_DIR)/test_elm_ref: $(REF_DIR)/test_elm_ref.o $(REF_DIR)/elm_ref.o $(BUILD)/libhyqfw.a
	$(CXX) $^ -o $@ -lm

EXTRA_TESTS += $(REF_DIR)/test_elm_ref
TEST_RUNS   += $(REF_DIR)/test_elm_ref
