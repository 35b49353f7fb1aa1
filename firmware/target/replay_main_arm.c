/*
 * replay_main_arm.c - main() of the Cortex-M4F image (qemu mps2-an386):
 *
 *   qemu-system-arm -M mps2-an386 -nographic -icount shift=0 \
 *     -semihosting-config enable=on,target=native,arg=hyq_replay,arg=SEQ,arg=OUT[,arg=target] \
 *     -kernel build/arm/hyq_replay.elf
 *
 * Reads the recorded sequence SEQ and writes the outputs OUT (host files, via
 * semihosting) with replay_run(); "target" runs the reference controller only.
 * Exit status 0, or 10 + the negated replay_status_t, 2 for bad arguments.
 */
#include <string.h>

#include "insn_counter.h"
#include "replay_core.h"
#include "semihost.h"
#include "startup_m4.h"

#ifdef ELM_LIBM_TANH
#define FAST_TANH_FLAG 0u
#else
#define FAST_TANH_FLAG 1u       /* the firmware's own tanh (fast_tanh.h) */
#endif

typedef struct {
    int32_t in, out;
    insn_counter_t ic;
} arm_io_t;

static hyq_ctrl_t g_ctrl;   /* the controller state: static storage, in .bss */

static int io_read(void *ctx, void *buf, uint32_t len)
{
    return semihost_read(((arm_io_t *)ctx)->in, buf, len) == 0u ? 0 : -1;
}

static int io_write(void *ctx, const void *buf, uint32_t len)
{
    return semihost_write(((arm_io_t *)ctx)->out, buf, len) == 0u ? 0 : -1;
}

static uint32_t io_mark(void *ctx)
{
    (void)ctx;
    return insn_counter_mark();
}

static uint32_t io_since(void *ctx, uint32_t mark)
{
    return insn_counter_since(&((arm_io_t *)ctx)->ic, mark);
}

/* "name: value\n" on the console, value in decimal with 3 decimals (no printf:
 * newlib's pulls in more than the image needs). */
static void put_milli(const char *name, uint32_t milli)
{
    char buf[64], digits[12];
    int n = 0;
    uint32_t v = milli / 1000u;
    do {
        digits[n++] = (char)('0' + v % 10u);
        v /= 10u;
    } while (v != 0u && n < 10);
    size_t len = strlen(name);
    if (len > sizeof(buf) - 18u)
        len = sizeof(buf) - 18u;
    memcpy(buf, name, len);
    while (n > 0)
        buf[len++] = digits[--n];
    buf[len++] = '.';
    buf[len++] = (char)('0' + (milli / 100u) % 10u);
    buf[len++] = (char)('0' + (milli / 10u) % 10u);
    buf[len++] = (char)('0' + milli % 10u);
    buf[len++] = '\n';
    buf[len] = '\0';
    semihost_puts(buf);
}

/* Splits buf in place at spaces; returns the number of words. */
static int split_words(char *buf, char **words, int max)
{
    int n = 0;
    char *p = buf;
    while (*p && n < max) {
        while (*p == ' ')
            *p++ = '\0';
        if (!*p)
            break;
        words[n++] = p;
        while (*p && *p != ' ')
            p++;
    }
    return n;
}

int main(void)
{
    static char cmdline[512];
    char *argv[8];
    if (semihost_cmdline(cmdline, sizeof(cmdline)) != 0) {
        semihost_puts("hyq image: no command line (qemu -semihosting-config ...,arg=...)\n");
        return 2;
    }
    const int argc = split_words(cmdline, argv, 8);
    if (argc < 3 || (argc == 4 && strcmp(argv[3], "target") != 0) || argc > 4) {
        semihost_puts("usage: hyq_replay SEQ OUT [target]\n");
        return 2;
    }
    arm_io_t io_ctx;
    io_ctx.in = semihost_open(argv[1], "rb");
    io_ctx.out = semihost_open(argv[2], "wb");
    if (io_ctx.in < 0 || io_ctx.out < 0) {
        semihost_puts("hyq image: cannot open the sequence or the output file\n");
        return 2;
    }
    insn_counter_init(&io_ctx.ic);
    put_milli("hyq image: instructions per SysTick count ", io_ctx.ic.insns_per_count_x1000);
    const replay_io_t io = { &io_ctx, io_read, io_write, io_mark, io_since };
    const replay_status_t st = replay_run(&g_ctrl, &io, argc == 4, FAST_TANH_FLAG);
    const replay_out_trailer_t trl = { REPLAY_TRL_MAGIC, startup_stack_used(), startup_stack_size(),
                                       io_ctx.ic.insns_per_count_x1000 };
    const int trl_rc = st == REPLAY_OK ? io_write(&io_ctx, &trl, sizeof(trl)) : 0;
    semihost_close(io_ctx.in);
    semihost_close(io_ctx.out);
    if (st != REPLAY_OK) {
        semihost_puts("hyq image: replay failed\n");
        return 10 - (int)st;
    }
    return trl_rc == 0 ? 0 : 10 - (int)REPLAY_ERR_WRITE;
}
