# test/kin: host helper that lets the pytest compare the firmware kinematics
# with an independent URDF chain (test/py/test_kinematics_urdf.py).
$(BUILD)/test/kin_dump: test/kin/kin_dump.c $(BUILD)/libhyqfw.a $(wildcard firmware/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $< -o $@ $(BUILD)/libhyqfw.a -lm
EXTRA_TESTS += $(BUILD)/test/kin_dump
