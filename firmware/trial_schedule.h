/*
 * trial_schedule.h - who drives the HFE/KFE joints and whether the readout
 * learns, tick by tick (the paper's training / closing / testing phases).
 *
 *  training  [0, train):        the trot generator drives; FORCE learns every
 *                               tick from warmup on.
 *  closing   [train, +closing): the network drives; training and prediction
 *                               ticks alternate in blocks of `block` ticks: with
 *                               w = (k - train) / closing rising 0 -> 1, tick k
 *                               trains iff (k - train) mod block < block (1 - w),
 *                               so the trained share falls linearly from 1 to 0
 *                               (the rule of the authors' corrected code).
 *  testing   [.., +test):       the network drives alone, no learning.
 */
#ifndef HYQ_TRIAL_SCHEDULE_H
#define HYQ_TRIAL_SCHEDULE_H

#include <stdint.h>

typedef enum { PHASE_TRAINING = 0, PHASE_CLOSING = 1, PHASE_TESTING = 2, PHASE_DONE = 3 } trial_phase_t;

typedef struct {
    uint32_t train_ticks;
    uint32_t closing_ticks;
    uint32_t test_ticks;
    uint32_t warmup_ticks;   /* no learning before this tick (scalers and buffer fill) */
    uint32_t block;          /* closing-phase alternation block [ticks], >= 1 */
} trial_schedule_t;

typedef struct {
    trial_phase_t phase;
    uint8_t train;           /* do one RLS update this tick */
    uint8_t net_drives;      /* the network's output drives HFE/KFE */
    uint8_t net_runs;        /* the network is evaluated this tick */
} trial_tick_t;

trial_tick_t trial_schedule_at(const trial_schedule_t *s, uint32_t tick);

#endif
