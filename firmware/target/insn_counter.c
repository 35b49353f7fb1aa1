/*
 * insn_counter.c - see insn_counter.h.
 */
#include "insn_counter.h"

#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_MASK 0x00FFFFFFu

/* 2 instructions per iteration (subs, bne): 2 * CALIB_LOOPS in total. */
#define CALIB_LOOPS 400000u

static void known_loop(uint32_t n)
{
    __asm__ volatile("1: subs %0, %0, #1\n\t"
                     "bne 1b"
                     : "+r"(n)
                     :
                     : "cc");
}

uint32_t insn_counter_mark(void)
{
    return SYST_CVR & SYST_MASK;
}

static uint32_t counts_since(uint32_t mark)
{
    /* SysTick counts down and wraps at 2^24. */
    return (mark - (SYST_CVR & SYST_MASK)) & SYST_MASK;
}

void insn_counter_init(insn_counter_t *ic)
{
    SYST_RVR = SYST_MASK;
    SYST_CVR = 0u;
    SYST_CSR = 0x5u;   /* ENABLE | CLKSOURCE = processor clock, no TICKINT */
    const uint32_t m = insn_counter_mark();
    known_loop(CALIB_LOOPS);
    uint32_t counts = counts_since(m);
    if (counts == 0u)
        counts = 1u;
    ic->insns_per_count_x1000 = (uint32_t)((2ull * CALIB_LOOPS * 1000ull + counts / 2u) / counts);
}

uint32_t insn_counter_since(const insn_counter_t *ic, uint32_t mark)
{
    return (uint32_t)(((uint64_t)counts_since(mark) * ic->insns_per_count_x1000 + 500u) / 1000u);
}
