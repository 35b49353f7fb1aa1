# tools/hyq_elm/hyq_elm.mk - ./hyq_elm, the network offline on recorded data
# (the firmware and the shared option tables; no HAL, no simulator).

HYQ_ELM_OBJS := $(patsubst %.c,$(BUILD)/%.o,$(wildcard tools/hyq_elm/*.c))
$(HYQ_ELM_OBJS): $(BUILD)/tools/hyq_elm/%.o: tools/hyq_elm/%.c | $(FW_GEN_HDR)
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(TOOLS_INC) $(DEPFLAGS) -c $< -o $@
hyq_elm: $(HYQ_ELM_OBJS) $(BUILD)/libhyqhost.a $(BUILD)/libhyqfw.a
	$(CC) $(LDFLAGS) -o $@ $(HYQ_ELM_OBJS) $(BUILD)/libhyqhost.a $(BUILD)/libhyqfw.a -lm
