# firmware/firmware.mk - the firmware for the host: build/libhyqfw.a (every
# firmware/*.c, compiled with the firmware's flags and include path only) and
# the constants it takes from the URDF, build/gen/firmware/hyq_robot_params.h.
# The library passes the no-heap check when it is made.

FW_GEN_HDR := $(GEN)/firmware/hyq_robot_params.h
$(FW_GEN_HDR): $(URDF) tools/hyqtools/gen_robot_params.py
	@mkdir -p $(dir $@)
	python3 tools/hyqtools/gen_robot_params.py $(URDF) $@

FW_SRCS := $(wildcard firmware/*.c)
FW_OBJS := $(patsubst %.c,$(BUILD)/%.o,$(FW_SRCS))
$(BUILD)/firmware/%.o: firmware/%.c | $(FW_GEN_HDR)
	@mkdir -p $(dir $@)
	$(CC) $(FW_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(BUILD)/libhyqfw.a: $(FW_OBJS)
	@rm -f $@
	ar rcs $@ $^
	@$(NO_HEAP) $@ || { rm -f $@; exit 1; }
