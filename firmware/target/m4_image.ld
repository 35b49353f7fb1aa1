/*
 * m4_image.ld - memory layout of the Cortex-M4F image, sized to the budget
 * of an STM32F4-class part: 1 MiB flash, 192 KiB RAM.  The link fails if the
 * image does not fit.  There is deliberately no heap: no .heap section, no
 * end/_end for a _sbrk, and the image provides no _sbrk, so anything that
 * pulls malloc in fails to link.
 *
 * Under qemu (mps2-an386) flash is the 4 MiB SSRAM1 at 0 and RAM the SSRAM2/3
 * at 0x20000000; only the budgeted parts are used.
 */
ENTRY(reset_handler)

MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 1024K
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 192K
}

STACK_SIZE = DEFINED(STACK_SIZE) ? STACK_SIZE : 8K;

SECTIONS
{
    .text :
    {
        KEEP(*(.vectors))
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    .ARM.exidx : { *(.ARM.exidx* .gnu.linkonce.armexidx.*) } > FLASH

    .data : ALIGN(4)
    {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(4)
    {
        __bss_start = .;
        *(.bss .bss.*)
        *(COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    /* The stack is part of the RAM budget: reserved here, it grows down from its top. */
    .stack (NOLOAD) : ALIGN(8)
    {
        __stack_limit = .;
        . += STACK_SIZE;
        __stack_top = .;
    } > RAM

    /DISCARD/ : { *(.init) *(.fini) *(.comment) }
}
