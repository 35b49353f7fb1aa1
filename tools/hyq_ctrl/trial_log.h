/*
 * trial_log.h - the trial log: an LCM event log (lcm-logger's format) of
 * hyq_tick_t records on channel HYQ_TICK, plus hyq_trial_t JSON records on
 * HYQ_TRIAL (options, at the start) and HYQ_SUMMARY (at the end).  Event time
 * stamps are simulated time in microseconds, so a trial's log is the same
 * bit for bit when the trial is.  Flushed every TRIAL_LOG_FLUSH_TICKS (100 ms
 * of simulated time): a killed trial leaves a readable log.
 */
#ifndef HYQ_TRIAL_LOG_H
#define HYQ_TRIAL_LOG_H

#include <stdint.h>
#include "hyq_tick_t.h"

#define TRIAL_LOG_FLUSH_TICKS 25

typedef struct trial_log trial_log_t;

/* path NULL (--no-log): a log that counts its events and writes none. */
trial_log_t *trial_log_open(const char *path, char *err, size_t errlen);
int  trial_log_json(trial_log_t *l, const char *channel, int64_t sim_us, const char *json);
int  trial_log_tick(trial_log_t *l, int64_t sim_us, const hyq_tick_t *rec);
void trial_log_close(trial_log_t *l);

/* Where a checkpoint finds the log (docs/checkpoints.md, "The program"):
 * the bytes written so far (flushed) and the events. */
typedef struct {
    uint64_t bytes;
    int64_t events;
} trial_log_pos_t;
trial_log_pos_t trial_log_position(trial_log_t *l);
/* SHA-256 of the bytes [from, to) of the log file at path: 0, or -1 with a message. */
int trial_log_digest(const char *path, uint64_t from, uint64_t to, uint8_t digest[32], char *err, size_t errlen);
/* Continues l with the events of another log: its bytes [from, to) (whose
 * SHA-256 must be `digest`), the event count then `events`.  0, or -1 with
 * a message. */
int trial_log_continue(trial_log_t *l, const char *path, uint64_t from, uint64_t to, int64_t events,
                       const uint8_t digest[32], char *err, size_t errlen);

#endif
