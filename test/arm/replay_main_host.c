/*
 * replay_main_host.c - the host build of the same harness as the Cortex-M4F
 * image (replay_core.c against the host libhyqfw.a), so the two outputs can
 * be compared tick by tick.
 *
 *   build/arm/hyq_replay_host SEQ OUT [target]
 */
#include <stdio.h>
#include <string.h>

#include "replay_core.h"

#ifdef ELM_LIBM_TANH
#define FAST_TANH_FLAG 0u
#else
#define FAST_TANH_FLAG 1u       /* the firmware's own tanh (fast_tanh.h) */
#endif

static hyq_ctrl_t g_ctrl;   /* large: static storage, as on the target */

static int io_read(void *ctx, void *buf, uint32_t len)
{
    return fread(buf, 1, len, ((FILE **)ctx)[0]) == len ? 0 : -1;
}

static int io_write(void *ctx, const void *buf, uint32_t len)
{
    return fwrite(buf, 1, len, ((FILE **)ctx)[1]) == len ? 0 : -1;
}

int main(int argc, char **argv)
{
    if (argc < 3 || argc > 4 || (argc == 4 && strcmp(argv[3], "target") != 0)) {
        fprintf(stderr, "usage: %s SEQ OUT [target]\n", argv[0]);
        return 2;
    }
    FILE *f[2] = { fopen(argv[1], "rb"), fopen(argv[2], "wb") };
    if (!f[0] || !f[1]) {
        fprintf(stderr, "%s: cannot open %s or %s\n", argv[0], argv[1], argv[2]);
        return 2;
    }
    const replay_io_t io = { f, io_read, io_write, NULL, NULL };
    const replay_status_t st = replay_run(&g_ctrl, &io, argc == 4, FAST_TANH_FLAG);
    const replay_out_trailer_t trl = { REPLAY_TRL_MAGIC, 0u, 0u, 0u };
    const int trl_rc = st == REPLAY_OK ? io_write(f, &trl, sizeof(trl)) : 0;
    fclose(f[0]);
    if (fclose(f[1]) != 0 || st != REPLAY_OK || trl_rc != 0) {
        fprintf(stderr, "%s: replay failed (%d)\n", argv[0], (int)st);
        return st != REPLAY_OK ? 10 - (int)st : 1;
    }
    return 0;
}
