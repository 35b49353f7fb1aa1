/*
 * semihost.h - ARM semihosting calls (BKPT 0xAB on M-profile): the emulated
 * image's only input/output.  The debugger or emulator (qemu
 * -semihosting-config enable=on,target=native) serves them on the host, so a
 * path names a host file.  Every call blocks until the host answers.
 */
#ifndef HYQ_SEMIHOST_H
#define HYQ_SEMIHOST_H

#include <stdint.h>

/* Opens a host file: mode "rb" or "wb".  A handle >= 0 or -1. */
int32_t semihost_open(const char *path, const char *mode);
int32_t semihost_close(int32_t handle);
/* Bytes NOT transferred (0 = all), as the semihosting spec defines them. */
uint32_t semihost_read(int32_t handle, void *buf, uint32_t len);
uint32_t semihost_write(int32_t handle, const void *buf, uint32_t len);
/* A NUL-terminated string to the host's console (stderr of qemu). */
void semihost_puts(const char *s);
/* The command line given to the emulator (qemu: -semihosting-config arg=...),
 * NUL-terminated in buf.  0, or -1 when there is none. */
int32_t semihost_cmdline(char *buf, uint32_t len);
/* Ends the emulation with this exit status. */
__attribute__((noreturn)) void semihost_exit(uint32_t status);

#endif
