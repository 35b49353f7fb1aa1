# tools/hyq_sim/hyq_sim.mk - ./hyq_sim, the simulated robot on a real CAN bus.

HYQ_SIM_OBJS := $(patsubst %.c,$(BUILD)/%.o,$(wildcard tools/hyq_sim/*.c))
$(HYQ_SIM_OBJS): $(BUILD)/tools/hyq_sim/%.o: tools/hyq_sim/%.c | $(FW_GEN_HDR) $(CAN_GEN)/.ok
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(TOOLS_INC) $(DEPFLAGS) -c $< -o $@
hyq_sim: $(HYQ_SIM_OBJS) $(HOST_LIBS)
	$(CXX) $(LDFLAGS) -o $@ $(HYQ_SIM_OBJS) $(HOST_LIBS) $(SIM_LIBS) -lm
