# firmware/arm.mk - the embedded target (docs/embedded.md).
#
#   make firmware-arm   cross-compile firmware/ for a Cortex-M4F, link the
#                       replay image (no heap), report flash / RAM use into
#                       build/firmware-arm.json
#   make test-c         also runs build/arm/test_arm_replay: the image under
#                       qemu (mps2-an386, semihosting) against the host build
#                       (rules in test/arm/arm.mk)
#   make bench          also runs bench-arm: instructions per tick (qemu -icount;
#                       rules and scripts in test/bench/)
#
# Variants of everything: std (the firmware as it ships: int8 W_in, the fast
# tanh of firmware/fast_tanh.h), libm (-DELM_LIBM_TANH: newlib's tanhf),
# wfloat (-DELM_W_IN_FLOAT: W_in in float32), and fma (instruction counts only).

ARM_DIR     := $(BUILD)/arm
ARM_CC      := arm-none-eabi-gcc
ARM_SIZE    := arm-none-eabi-size
ARM_NM      := arm-none-eabi-nm
ARM_QEMU    := qemu-system-arm
ARM_ARCH    := -mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb
# -ffp-contract=off: no fused multiply-add, like the x86-64 host build (no
# -mfma there), so the two builds round the same way; what is left between
# them is libm (newlib vs glibc tanhf/sinf/cosf/...).
ARM_FP      := -ffp-contract=off
ARM_CFLAGS  := -std=c11 $(WARN) -Wstrict-prototypes -Wshadow -Wdouble-promotion -O2 -g \
               $(ARM_ARCH) $(ARM_FP) -ffunction-sections -fdata-sections \
               -Ifirmware/target $(FW_INC)
ARM_LD      := firmware/target/m4_image.ld
# nano.specs: newlib-nano's libc and libm; no nosys.specs and no _sbrk of our
# own, so anything that pulls in the heap allocator (it needs _sbrk) cannot link.
ARM_LDFLAGS := $(ARM_ARCH) --specs=nano.specs -nostartfiles -T $(ARM_LD) -Wl,--gc-sections
ARM_LIBS    := -lm -lc -lgcc
ARM_TGT     := startup_m4 semihost insn_counter replay_core replay_main_arm
ARM_FW_NAMES := $(patsubst firmware/%.c,%,$(wildcard firmware/*.c))
ARM_VFLAGS_std    :=
ARM_VFLAGS_libm   := -DELM_LIBM_TANH
ARM_VFLAGS_wfloat := -DELM_W_IN_FLOAT
# fma: gcc's default contraction (vfma), for the instruction count only.
ARM_VFLAGS_fma    := -ffp-contract=fast
ARM_VARIANTS      := std libm wfloat fma

$(BUILD)/.arm-deps-ok: tools/setup_deps.sh
	@mkdir -p $(BUILD)
	@tools/setup_deps.sh arm
	@touch $@

# $(1) = variant
define ARM_VARIANT
$(ARM_DIR)/$(1)/fw/%.o: firmware/%.c | $(FW_GEN_HDR) $(BUILD)/.arm-deps-ok
	@mkdir -p $$(dir $$@)
	$(ARM_CC) $$(ARM_CFLAGS) $(ARM_VFLAGS_$(1)) $(DEPFLAGS) -c $$< -o $$@
$(ARM_DIR)/$(1)/tgt/%.o: firmware/target/%.c | $(FW_GEN_HDR) $(BUILD)/.arm-deps-ok
	@mkdir -p $$(dir $$@)
	$(ARM_CC) $$(ARM_CFLAGS) $(ARM_VFLAGS_$(1)) $(DEPFLAGS) -c $$< -o $$@
# The same hot-loop flags as the host build (firmware/elm.mk).
$(ARM_DIR)/$(1)/fw/elm.o $(ARM_DIR)/$(1)/fw/rls.o $(ARM_DIR)/$(1)/fw/elm_forward.o: ARM_CFLAGS += -funroll-loops
$(ARM_DIR)/$(1)/hyq_replay.elf: $(patsubst %,$(ARM_DIR)/$(1)/fw/%.o,$(ARM_FW_NAMES)) \
                                 $(patsubst %,$(ARM_DIR)/$(1)/tgt/%.o,$(ARM_TGT)) $(ARM_LD)
	$(ARM_CC) $(ARM_LDFLAGS) -Wl,-Map=$$(basename $$@).map -o $$@ $$(filter %.o,$$^) $(ARM_LIBS)
	@$(NO_HEAP) --nm $(ARM_NM) $$@ || { rm -f $$@; exit 1; }
# The host build of the same harness (its host main is test/arm/replay_main_host.c).
$(ARM_DIR)/$(1)/host/%.o: firmware/target/%.c | $(FW_GEN_HDR)
	@mkdir -p $$(dir $$@)
	$(CC) $$(FW_CFLAGS) -Ifirmware/target $(ARM_VFLAGS_$(1)) $(DEPFLAGS) -c $$< -o $$@
$(ARM_DIR)/$(1)/host/%.o: test/arm/%.c | $(FW_GEN_HDR)
	@mkdir -p $$(dir $$@)
	$(CC) $$(FW_CFLAGS) -Ifirmware/target $(ARM_VFLAGS_$(1)) $(DEPFLAGS) -c $$< -o $$@
$(ARM_DIR)/$(1)/host_fw/%.o: firmware/%.c | $(FW_GEN_HDR)
	@mkdir -p $$(dir $$@)
	$(CC) $$(FW_CFLAGS) -Ifirmware/target $(ARM_VFLAGS_$(1)) $(DEPFLAGS) -c $$< -o $$@
$(ARM_DIR)/$(1)/host_fw/elm.o $(ARM_DIR)/$(1)/host_fw/rls.o $(ARM_DIR)/$(1)/host_fw/elm_forward.o \
$(ARM_DIR)/$(1)/host_fw/elm_forward_x86.o: FW_CFLAGS += $(ELM_HOT_FLAGS)
endef
$(foreach v,$(ARM_VARIANTS),$(eval $(call ARM_VARIANT,$(v))))

# std replays against the project's own host library; libm and wfloat against
# the host firmware objects compiled with the same option.
$(ARM_DIR)/std/hyq_replay_host: $(ARM_DIR)/std/host/replay_core.o $(ARM_DIR)/std/host/replay_main_host.o $(BUILD)/libhyqfw.a
	$(CC) -o $@ $^ -lm
define ARM_HOST_REPLAY
$(ARM_DIR)/$(1)/hyq_replay_host: $(ARM_DIR)/$(1)/host/replay_core.o $(ARM_DIR)/$(1)/host/replay_main_host.o \
                                 $(patsubst %,$(ARM_DIR)/$(1)/host_fw/%.o,$(ARM_FW_NAMES))
	$(CC) -o $$@ $$^ -lm
endef
$(foreach v,libm wfloat,$(eval $(call ARM_HOST_REPLAY,$(v))))

# Sizes of the controller's parts as the target compiler sees them, both W_in forms.
$(ARM_DIR)/mem_layout.o: firmware/target/mem_layout.c | $(FW_GEN_HDR) $(BUILD)/.arm-deps-ok
	@mkdir -p $(dir $@)
	$(ARM_CC) $(ARM_CFLAGS) $(DEPFLAGS) -c $< -o $@
$(ARM_DIR)/mem_layout_wfloat.o: firmware/target/mem_layout.c | $(FW_GEN_HDR) $(BUILD)/.arm-deps-ok
	@mkdir -p $(dir $@)
	$(ARM_CC) $(ARM_CFLAGS) $(ARM_VFLAGS_wfloat) $(DEPFLAGS) -c $< -o $@

.PHONY: firmware-arm
firmware-arm: $(ARM_DIR)/std/hyq_replay.elf $(ARM_DIR)/libm/hyq_replay.elf $(ARM_DIR)/wfloat/hyq_replay.elf \
              $(ARM_DIR)/mem_layout.o $(ARM_DIR)/mem_layout_wfloat.o
	python3 test/bench/arm/size_report.py --size $(ARM_SIZE) --nm $(ARM_NM) --cc $(ARM_CC) \
	    --layout $(ARM_DIR)/mem_layout.o --layout-wfloat $(ARM_DIR)/mem_layout_wfloat.o \
	    --image std=$(ARM_DIR)/std/hyq_replay.elf --image libm_tanh=$(ARM_DIR)/libm/hyq_replay.elf \
	    --image w_in_float=$(ARM_DIR)/wfloat/hyq_replay.elf --flags "$(ARM_CFLAGS)" > $(BUILD)/firmware-arm.json.tmp
	@mv $(BUILD)/firmware-arm.json.tmp $(BUILD)/firmware-arm.json
	@cat $(BUILD)/firmware-arm.json
