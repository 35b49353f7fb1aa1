/*
 * replay_format.h - the two binary files of the embedded-target check.
 *
 *   sequence file (written by record_trial on the host, read by both replays):
 *       replay_seq_header_t, then n_ticks x replay_seq_tick_t
 *   output file (written by each replay, host or emulated target):
 *       replay_out_header_t, then n_ticks x replay_out_tick_t, then
 *       replay_out_trailer_t (what the run measured about itself)
 *
 * Both ends are little-endian and every member is 4 bytes wide, so the structs
 * have the same layout on x86-64 and on ARM EABI (checked below); enums are not
 * stored as such because arm-none-eabi uses short enums.
 */
#ifndef HYQ_REPLAY_FORMAT_H
#define HYQ_REPLAY_FORMAT_H

#include <stdint.h>
#include "controller.h"
#include "hyq_types.h"

#define REPLAY_SEQ_MAGIC 0x32514553u   /* "SEQ2": sensors carry the joint torques */
#define REPLAY_OUT_MAGIC 0x3154554fu   /* "OUT1" */
#define REPLAY_TRL_MAGIC 0x314c5254u   /* "TRL1" */

/* The controller configuration that differs from hyq_ctrl_config_default(). */
typedef struct {
    uint32_t magic, n_ticks;
    uint32_t mode, stance;               /* ctrl_mode_t, ctrl_stance_t */
    uint32_t train_ticks, closing_ticks, test_ticks, warmup_ticks;
    uint32_t delay_start_tick, delay_len_ticks, delay_ticks;
    uint32_t hidden, taps, net_seed;
    uint32_t reserved[2];
} replay_seq_header_t;

typedef struct {
    uint32_t now_us_lo, now_us_hi;       /* HAL clock of the tick */
    hyq_sensors_t sensors;
} replay_seq_tick_t;

typedef struct {
    uint32_t magic, n_ticks;
    uint32_t ctrl_state_bytes;           /* sizeof(hyq_ctrl_t) on the writer */
    uint32_t counts_insns;               /* 1: insns[] below is meaningful */
    uint32_t fast_tanh;                  /* 1: fast_tanh.h (0: built with ELM_LIBM_TANH) */
    uint32_t reserved[3];
} replay_out_header_t;

typedef struct {
    uint32_t tick;
    uint32_t insns;                      /* instructions of this hyq_ctrl_step (target only) */
    uint32_t phase, trained, net_drives; /* telemetry: what kind of tick it was */
    uint32_t net_runs;                   /* the network was evaluated */
    float tau[HYQ_NUM_JOINTS];
    float y_pred[ELM_NUM_OUTPUTS];
    float q_des[HYQ_NUM_JOINTS];
    float nrmse;
} replay_out_tick_t;

typedef struct {
    uint32_t magic;
    uint32_t stack_used_bytes;           /* high-water mark of the stack (target; 0 on the host) */
    uint32_t stack_size_bytes;           /* what the linker script reserved */
    uint32_t insns_per_count_x1000;      /* calibration of the instruction counter */
} replay_out_trailer_t;

_Static_assert(sizeof(hyq_sensors_t) == 196, "hyq_sensors_t layout changed: update replay_format.h");
_Static_assert(sizeof(replay_seq_header_t) == 64, "sequence header layout");
_Static_assert(sizeof(replay_seq_tick_t) == 204, "sequence record layout");
_Static_assert(sizeof(replay_out_header_t) == 32, "output header layout");
_Static_assert(sizeof(replay_out_tick_t) == 24 + 4 * (12 + 16 + 12 + 1), "output record layout");

_Static_assert(sizeof(replay_out_trailer_t) == 16, "output trailer layout");

#endif
