# test/fuzz/can_frame.mk - the CAN receive side (hyq_can_accept + hyq_can_read_*)
# as a libFuzzer target, with a make -> accept -> read round-trip oracle.
# Registered through FUZZ_EXTRA_TARGETS, so this file must be read before
# fuzz.mk (it is: the fragments are included in sorted order).  The seed
# corpus (test/fuzz/corpus/can_frame/) holds real frames of a vbus trial,
# written by test/fuzz/can_frame_seeds.py.
FUZZ_EXTRA_TARGETS += can_frame

$(BUILD)/fuzz/fuzz_can_frame: test/fuzz/fuzz_can_frame.c hal/can/hyq_can_map.c hal/can/can_e2e.c $(CAN_GEN)/.ok $(CAN_HDRS)
	@mkdir -p $(dir $@)
	clang-14 -std=c11 $(FUZZ_FLAGS) $(FUZZ_INC) $(filter %.c,$^) $(CAN_GEN)/hyq_can.c -o $@
