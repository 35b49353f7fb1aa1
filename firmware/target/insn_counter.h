/*
 * insn_counter.h - counts executed instructions on the emulated Cortex-M4.
 *
 * The M4 under qemu has no DWT cycle counter, but its SysTick runs on the
 * virtual clock, and with `qemu -icount shift=0` the virtual clock advances
 * exactly 1 ns per executed instruction.  SysTick then decrements once per
 * (1 GHz / SysTick clock) instructions (40 on mps2-an386, 25 MHz).  The ratio
 * is measured, not assumed: insn_counter_init() times a loop of known length.
 * Without -icount the figures are meaningless (wall-clock driven).
 */
#ifndef HYQ_INSN_COUNTER_H
#define HYQ_INSN_COUNTER_H

#include <stdint.h>

typedef struct {
    uint32_t insns_per_count_x1000;  /* calibrated, x1000 for sub-count precision */
} insn_counter_t;

/* Starts SysTick free-running (24 bit, no interrupt) and calibrates. */
void insn_counter_init(insn_counter_t *ic);
/* A mark to measure from. */
uint32_t insn_counter_mark(void);
/* Instructions since the mark; the interval must stay under 2^24 SysTick counts. */
uint32_t insn_counter_since(const insn_counter_t *ic, uint32_t mark);

#endif
