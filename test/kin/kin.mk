# test/kin/kin.mk - KIN_DUMP: the firmware's kinematics on stdin/stdout, so that
# test/py/test_kinematics_urdf.py compares them with an independent URDF chain.

KIN_DUMP := $(BUILD)/test/kin_dump
$(KIN_DUMP): test/kin/kin_dump.c $(BUILD)/libhyqfw.a
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(FW_INC) $(DEPFLAGS) $< -o $@ $(BUILD)/libhyqfw.a -lm
