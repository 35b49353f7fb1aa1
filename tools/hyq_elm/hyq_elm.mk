# tools/hyq_elm: the offline ELM tool ./hyq_elm (host C, links the firmware).
HYQ_ELM_SRCS := $(wildcard tools/hyq_elm/*.c)
HYQ_ELM_OBJS := $(patsubst %.c,$(BUILD)/%.o,$(HYQ_ELM_SRCS))
$(BUILD)/tools/hyq_elm/%.o: tools/hyq_elm/%.c $(wildcard tools/hyq_elm/*.h firmware/*.h)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) -c $< -o $@
HYQ_ELM_OBJS += $(BUILD)/tools/common/cli.o $(BUILD)/tools/common/json_out.o
hyq_elm: $(HYQ_ELM_OBJS) $(BUILD)/libhyqfw.a
	$(CC) -o $@ $(HYQ_ELM_OBJS) $(BUILD)/libhyqfw.a -lm
PROGRAMS += hyq_elm
