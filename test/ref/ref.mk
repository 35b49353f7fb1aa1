# test/ref/ref.mk - REF_TESTS: the Eigen (double) reference of the firmware's
# ELM + RLS and the test comparing the two (the ELM benchmark, which uses the
# reference too, is in test/bench/).

REF_DIR := $(BUILD)/test/ref
$(REF_DIR)/%.o: test/ref/%.cpp | $(FW_GEN_HDR)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) $(FW_INC) -Itest/c $(DEPFLAGS) -c $< -o $@
$(REF_DIR)/test_elm_ref: $(REF_DIR)/test_elm_ref.o $(REF_DIR)/elm_ref.o $(BUILD)/libhyqfw.a
	$(CXX) $^ -o $@ -lm
REF_TESTS := $(REF_DIR)/test_elm_ref
