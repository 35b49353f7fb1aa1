/*
 * startup_m4.c - reset and fault entry of the Cortex-M4F image: copy .data,
 * zero .bss, switch the FPU on, run main(), leave through semihosting.
 * The symbols come from m4_image.ld.
 */
#include <stdint.h>
#include <string.h>

#include "semihost.h"
#include "startup_m4.h"

extern uint32_t __data_start, __data_end, __data_load, __bss_start, __bss_end, __stack_limit, __stack_top;
extern int main(void);

void reset_handler(void);
void fault_handler(void);

#define STACK_PAINT 0x5AC35AC3u

/* Fills the unused stack below the current frame with a pattern. */
static void paint_stack(void)
{
    uint32_t *sp;
    __asm__ volatile("mov %0, sp" : "=r"(sp));
    for (uint32_t *p = &__stack_limit; p < sp - 16; p++)
        *p = STACK_PAINT;
}

uint32_t startup_stack_used(void)
{
    const uint32_t *p = &__stack_limit;
    while (p < &__stack_top && *p == STACK_PAINT)
        p++;
    return (uint32_t)((const char *)&__stack_top - (const char *)p);
}

uint32_t startup_stack_size(void)
{
    return (uint32_t)((const char *)&__stack_top - (const char *)&__stack_limit);
}

#define SCB_CPACR (*(volatile uint32_t *)0xE000ED88u)

void reset_handler(void)
{
    /* CP10/CP11 full access: without it the first float instruction faults. */
    SCB_CPACR |= 0xFu << 20;
    __asm__ volatile("dsb\n\tisb" ::: "memory");
    memcpy(&__data_start, &__data_load, (size_t)((char *)&__data_end - (char *)&__data_start));
    memset(&__bss_start, 0, (size_t)((char *)&__bss_end - (char *)&__bss_start));
    paint_stack();
    semihost_exit((uint32_t)main());
}

void fault_handler(void)
{
    semihost_puts("hyq image: fault (HardFault/MemManage/BusFault/UsageFault)\n");
    semihost_exit(3u);
}

/* Initial stack pointer, then the exception vectors the core may take here. */
__attribute__((section(".vectors"), used)) static void (*const VECTORS[16])(void) = {
    (void (*)(void))(uintptr_t)&__stack_top,
    reset_handler,
    fault_handler, /* NMI */
    fault_handler, /* HardFault */
    fault_handler, /* MemManage */
    fault_handler, /* BusFault */
    fault_handler, /* UsageFault */
    0, 0, 0, 0,
    fault_handler, /* SVCall */
    fault_handler, /* DebugMonitor */
    0,
    fault_handler, /* PendSV */
    fault_handler, /* SysTick: never enabled as an interrupt */
};
