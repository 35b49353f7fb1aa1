# tools/hyq_ctrl/hyq_ctrl.mk - ./hyq_ctrl, the trial program: its objects, the
# layers below (HOST_LIBS), the LCM codecs and the simulator's libraries.

HYQ_CTRL_OBJS := $(patsubst %.c,$(BUILD)/%.o,$(wildcard tools/hyq_ctrl/*.c))
$(HYQ_CTRL_OBJS): $(BUILD)/tools/hyq_ctrl/%.o: tools/hyq_ctrl/%.c | $(FW_GEN_HDR) $(LCM_GEN)/.ok $(CAN_GEN)/.ok
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(TOOLS_INC) $(DEPFLAGS) -c $< -o $@
hyq_ctrl: $(HYQ_CTRL_OBJS) $(HOST_LIBS) $(BUILD)/libhyqlcm.a
	$(CXX) $(LDFLAGS) -o $@ $(HYQ_CTRL_OBJS) $(HOST_LIBS) $(BUILD)/libhyqlcm.a $(SIM_LIBS) $(LCM_LIBS) -lm
