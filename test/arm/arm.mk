# test/arm/arm.mk - ARM_TESTS: the embedded-target check run by make test-c
# (docs/embedded.md): the Cortex-M4F image (firmware/arm.mk) under qemu against
# the host build, on a recorded real trial, and the negative test of "no heap".

# A short real trial on the host (ODE through the HAL): the recorded input sequence.
$(ARM_DIR)/record_trial: test/arm/record_trial.c $(ARM_DIR)/std/host/replay_core.o $(HOST_LIBS)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(TEST_INC) -Ifirmware/target $(DEPFLAGS) -c $< -o $@.o
	$(CXX) -o $@ $@.o $(ARM_DIR)/std/host/replay_core.o $(HOST_LIBS) $(SIM_LIBS)
$(ARM_DIR)/trial_seq.bin: $(ARM_DIR)/record_trial $(URDF)
	HYQ_URDF=$(URDF) $< $@.tmp $(ARM_DIR)/trial_live.bin && mv $@.tmp $@

# Negative test of "no heap": an object that allocates (test/arm/heap_probe.c,
# outside firmware/ on purpose), linked like the image, must fail; the same
# object without the call (control) must link.
$(ARM_DIR)/heap_probe.o: test/arm/heap_probe.c $(BUILD)/.arm-deps-ok
	@mkdir -p $(dir $@)
	$(ARM_CC) $(ARM_CFLAGS) -DPROBE_USES_HEAP -c $< -o $@
$(ARM_DIR)/heap_probe_control.o: test/arm/heap_probe.c $(BUILD)/.arm-deps-ok
	@mkdir -p $(dir $@)
	$(ARM_CC) $(ARM_CFLAGS) -c $< -o $@

# The emulation check (CMocka, host): runs qemu and the host replays itself.
ARM_TEST_DEFS := -DARM_DIR='"$(ARM_DIR)"' -DARM_QEMU='"$(ARM_QEMU)"' \
                 -DARM_LINK='"$(ARM_CC) $(ARM_LDFLAGS)"' -DARM_LIBS='"$(ARM_LIBS)"'
$(ARM_DIR)/test_arm_replay: test/arm/test_arm_replay.c firmware/arm.mk \
                            $(patsubst %,$(ARM_DIR)/%/hyq_replay.elf,std libm wfloat) \
                            $(patsubst %,$(ARM_DIR)/%/hyq_replay_host,std libm wfloat) \
                            $(ARM_DIR)/trial_seq.bin $(ARM_DIR)/heap_probe.o $(ARM_DIR)/heap_probe_control.o
	$(CC) $(HOST_CFLAGS) $(FW_INC) -Ifirmware/target $(ARM_TEST_DEFS) $(DEPFLAGS) $< -o $@ -lcmocka -lm
ARM_TESTS := $(ARM_DIR)/test_arm_replay
