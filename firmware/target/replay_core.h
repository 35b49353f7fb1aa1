/*
 * replay_core.h - the harness shared by the host replay and the emulated
 * Cortex-M4 image: feed a recorded sensor sequence through hyq_ctrl_step()
 * tick by tick and write what the controller commanded.  Pure firmware-style
 * C (no OS, no heap); the I/O and the instruction counter come from the caller.
 */
#ifndef HYQ_REPLAY_CORE_H
#define HYQ_REPLAY_CORE_H

#include <stdint.h>
#include "controller.h"
#include "replay_format.h"

typedef struct {
    void *ctx;
    /* Exactly len bytes or failure: 0 on success, negative otherwise. */
    int (*read)(void *ctx, void *buf, uint32_t len);
    int (*write)(void *ctx, const void *buf, uint32_t len);
    /* Optional (NULL on the host): instructions executed since a mark. */
    uint32_t (*mark)(void *ctx);
    uint32_t (*insns_since)(void *ctx, uint32_t mark);
} replay_io_t;

typedef enum {
    REPLAY_OK = 0,
    REPLAY_ERR_READ = -1,        /* short sequence file */
    REPLAY_ERR_MAGIC = -2,       /* not a sequence file */
    REPLAY_ERR_CONFIG = -3,      /* hyq_ctrl_init refused the configuration */
    REPLAY_ERR_WRITE = -4,
} replay_status_t;

/* The controller configuration of a recorded trial: the defaults plus the
 * header's fields.  The recorder uses it too, so both runs are the same. */
void replay_config(const replay_seq_header_t *h, hyq_ctrl_config_t *cfg);

/* The output record of the tick c just ran (insns left 0). */
void replay_record_tick(const hyq_ctrl_t *c, const hyq_command_t *cmd, replay_out_tick_t *o);

/* Reads the header and every tick from io, runs the controller in *c (caller's
 * storage: it is large), writes the output file.  force_target: ignore the
 * recorded mode and run the reference controller only (CTRL_MODE_TARGET). */
replay_status_t replay_run(hyq_ctrl_t *c, const replay_io_t *io, int force_target, uint32_t fast_tanh);

#endif
