/*
 * semihost.c - see semihost.h.  Operation numbers and argument blocks are
 * those of the ARM semihosting specification (v2).
 */
#include "semihost.h"

#include <string.h>

enum {
    SYS_OPEN = 0x01, SYS_CLOSE = 0x02, SYS_WRITE0 = 0x04, SYS_WRITE = 0x05, SYS_READ = 0x06,
    SYS_GET_CMDLINE = 0x15, SYS_EXIT_EXTENDED = 0x20,
};
#define ADP_STOPPED_APPLICATION_EXIT 0x20026u

/* r0 = operation, r1 = argument (usually a pointer to a block); result in r0.
 * "memory" because the host reads and writes the blocks behind our back. */
static int32_t semihost_call(uint32_t op, const void *arg)
{
    register uint32_t r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
    return (int32_t)r0;
}

int32_t semihost_open(const char *path, const char *mode)
{
    /* Mode index into the spec's fopen table: r=0 rb=1 w=4 wb=5. */
    const uint32_t m = strcmp(mode, "rb") == 0 ? 1u : strcmp(mode, "wb") == 0 ? 5u : strcmp(mode, "w") == 0 ? 4u : 0u;
    const uint32_t block[3] = { (uint32_t)(uintptr_t)path, m, (uint32_t)strlen(path) };
    return semihost_call(SYS_OPEN, block);
}

int32_t semihost_close(int32_t handle)
{
    const uint32_t block[1] = { (uint32_t)handle };
    return semihost_call(SYS_CLOSE, block);
}

uint32_t semihost_read(int32_t handle, void *buf, uint32_t len)
{
    const uint32_t block[3] = { (uint32_t)handle, (uint32_t)(uintptr_t)buf, len };
    return (uint32_t)semihost_call(SYS_READ, block);
}

uint32_t semihost_write(int32_t handle, const void *buf, uint32_t len)
{
    const uint32_t block[3] = { (uint32_t)handle, (uint32_t)(uintptr_t)buf, len };
    return (uint32_t)semihost_call(SYS_WRITE, block);
}

void semihost_puts(const char *s)
{
    (void)semihost_call(SYS_WRITE0, s);
}

int32_t semihost_cmdline(char *buf, uint32_t len)
{
    uint32_t block[2] = { (uint32_t)(uintptr_t)buf, len };
    return semihost_call(SYS_GET_CMDLINE, block) == 0 ? 0 : -1;
}

void semihost_exit(uint32_t status)
{
    /* The extended form carries the exit status (the plain SYS_EXIT only
     * tells "success" from "failure" on AArch32). */
    const uint32_t block[2] = { ADP_STOPPED_APPLICATION_EXIT, status };
    (void)semihost_call(SYS_EXIT_EXTENDED, block);
    for (;;) {
    }
}
