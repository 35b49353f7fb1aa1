# firmware/elm.mk - extra flags for the two hot loops of the reflex network.
# -funroll-loops lets gcc keep the hidden layer's ELM_BLOCK running sums and
# the RLS column sweeps in vector registers instead of spilling them every
# input (measured with `make bench`: hidden layer ~2.8x faster at -O2 on x86-64;
# see docs/network.md).  Only these two objects; everything else stays at $(OPT).
$(BUILD)/firmware/elm.o $(BUILD)/firmware/rls.o: FW_CFLAGS += -funroll-loops
