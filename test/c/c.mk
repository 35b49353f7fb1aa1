# test/c/c.mk - the CMocka unit tests (make test-c runs them):
#   FW_TESTS   test/c/test_*.c but the bus's: the firmware alone (fake clock,
#              fake sensors), linked with build/libhyqfw.a only
#   CAN_TESTS  test/c/test_can_*.c: the bus's codec, E2E, transports, faults,
#              with the HAL and the in-process simulator

CAN_TESTS := $(patsubst test/c/%.c,$(BUILD)/test/%,$(wildcard test/c/test_can_*.c))
FW_TESTS  := $(filter-out $(CAN_TESTS),$(patsubst test/c/%.c,$(BUILD)/test/%,$(wildcard test/c/test_*.c)))

$(FW_TESTS): $(BUILD)/test/%: test/c/%.c $(BUILD)/libhyqfw.a
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(FW_INC) -Itest/c $(DEPFLAGS) $< -o $@ $(BUILD)/libhyqfw.a -lcmocka -lm
$(CAN_TESTS): $(BUILD)/test/%: test/c/%.c $(HOST_LIBS) | $(CAN_GEN)/.ok
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(TEST_INC) $(DEPFLAGS) -c $< -o $@.o
	$(CXX) $(LDFLAGS) $@.o -o $@ $(HOST_LIBS) $(SIM_LIBS) -lcmocka -lm
