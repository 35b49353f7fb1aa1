# sim_bridge/sim.mk - the simulated robot: build/libhyqsim.a with the ODE HyQ
# (C++, on the ODE that tools/build_ode.sh builds), the world (world.c: the world's options, simulator <-> firmware
# types) and the robot's bus nodes (bus/, on the CAN protocol).

SIM_SRCS := $(wildcard sim_bridge/*.cpp sim_bridge/*.c sim_bridge/bus/*.c)
SIM_OBJS := $(patsubst %,$(BUILD)/%.o,$(basename $(SIM_SRCS)))
$(ODE_LIB): tools/build_ode.sh | $(BUILD)/.deps-ok
	@rm -f $(ODE_DIR)/.ok
	@tools/build_ode.sh $(ODE_DIR)
$(BUILD)/sim_bridge/%.o: sim_bridge/%.cpp | $(FW_GEN_HDR) $(ODE_LIB)
	@mkdir -p $(dir $@)
	$(CXX) $(CXXFLAGS) $(SIM_INC) $(DEPFLAGS) -c $< -o $@
$(BUILD)/sim_bridge/%.o: sim_bridge/%.c | $(FW_GEN_HDR) $(CAN_GEN)/.ok
	@mkdir -p $(dir $@)
	$(CC) $(HOST_CFLAGS) $(SIM_INC) $(DEPFLAGS) -c $< -o $@
$(BUILD)/libhyqsim.a: $(SIM_OBJS)
	@rm -f $@
	ar rcs $@ $^
