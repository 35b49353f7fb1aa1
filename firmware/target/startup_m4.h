/*
 * startup_m4.h - what the image's startup code measures for main().
 */
#ifndef HYQ_STARTUP_M4_H
#define HYQ_STARTUP_M4_H

#include <stdint.h>

/* Bytes of stack ever used (high-water mark of the painted stack). */
uint32_t startup_stack_used(void);
/* Bytes of stack the linker script reserved. */
uint32_t startup_stack_size(void);

#endif
