# firmware/elm.mk - build options of the reflex network (docs/network.md §4-5).
#
# Host programs hold bigger networks than the Cortex-M4F: the maxima are
# compile-time constants, the same for every object that includes elm.h
# (firmware, host programs, tests, the C++ reference), so they go on all three
# flag sets.  The target build (firmware/arm.mk) keeps elm.h's own 80 / 80.
HOST_NET_MAX ?= -DELM_MAX_HIDDEN=320 -DELM_MAX_TAPS=160
# W_in's storage form: int8 (default) or float (the float32 option).
ELM_W_IN ?= int8
ifeq ($(ELM_W_IN),float)
HOST_NET_MAX += -DELM_W_IN_FLOAT
else ifneq ($(ELM_W_IN),int8)
$(error ELM_W_IN must be int8 or float)
endif
# PORTABLE=1: no x86 kernels and no per-ISA clones (the plain C everywhere),
# to compare against the vector paths (docs/network.md §5).
ifeq ($(PORTABLE),1)
HOST_NET_MAX += -DHYQ_PORTABLE_ONLY
endif
FW_CFLAGS   += $(HOST_NET_MAX)
HOST_CFLAGS += $(HOST_NET_MAX)
CXXFLAGS    += $(HOST_NET_MAX)

# No fused multiply-add anywhere in the firmware: gcc's ISO C mode already
# leaves it off, clang's default would fuse in the AVX clones only, and then
# the clones and the portable code would round differently.
FW_CFLAGS += -ffp-contract=off

# -funroll-loops lets gcc keep the hidden layer's running sums and the RLS
# column sweeps in registers instead of spilling them every input (at -O2 on
# x86-64 the float hidden layer was ~2.8x faster); gcc's dynamic vector cost
# model (its -O2 default vectorises no loop that needs a remainder) is what
# turns the activation's fast tanh into a vector loop.  clang (the sanitizer
# build) vectorises those at -O2 anyway and has no such option.  Only these
# objects; everything else stays at $(OPT).
ELM_HOT_FLAGS = -funroll-loops $(if $(findstring clang,$(CC)),,-fvect-cost-model=dynamic)
$(BUILD)/firmware/elm.o $(BUILD)/firmware/rls.o $(BUILD)/firmware/elm_forward.o \
$(BUILD)/firmware/elm_forward_x86.o: FW_CFLAGS += $(ELM_HOT_FLAGS)
