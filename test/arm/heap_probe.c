/*
 * heap_probe.c - the negative test of "the image has no heap": linked with the
 * image's linker script and libraries, the PROBE_USES_HEAP build must fail (malloc
 * needs _sbrk, which nothing provides); the control build, identical but for the
 * call, must link (so the failure is the heap's and nothing else's).
 * Used by test/arm/test_arm_replay.c.  It lives in test/, not firmware/: firmware/
 * must not reach the heap, and this file exists only to prove it cannot.
 */
#include <stdint.h>
#include <stdlib.h>

void reset_handler(void);
extern uint32_t __stack_top;

static volatile uintptr_t g_sink;

void reset_handler(void)
{
#ifdef PROBE_USES_HEAP
    g_sink = (uintptr_t)malloc(16);
#else
    g_sink = 16u;
#endif
    for (;;) {
    }
}

__attribute__((section(".vectors"), used)) static void (*const VECTORS[2])(void) = {
    (void (*)(void))(uintptr_t)&__stack_top,
    reset_handler,
};
