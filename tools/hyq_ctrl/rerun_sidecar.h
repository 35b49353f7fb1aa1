/*
 * rerun_sidecar.h - hyq_ctrl --rerun=ADDR: the trial log, as it is written, piped into a
 * Python process (python -m hyqtools.hyq_rerun --connect=ADDR -) that forwards it to a Rerun viewer.
 * Rerun has no C SDK; the trial log already is the telemetry, so the sidecar reads exactly
 * the bytes of trial.lcmlog (same framing, flushed every TRIAL_LOG_FLUSH_TICKS).
 * The start waits until the sidecar has found the viewer (or failed, saying why on stderr).
 */
#ifndef HYQ_RERUN_SIDECAR_H
#define HYQ_RERUN_SIDECAR_H

#include <stddef.h>
#include "trial_log.h"

typedef struct rerun_sidecar rerun_sidecar_t;

/* argv: the sidecar's command line (NULL-terminated), started with its stdin on a pipe. */
rerun_sidecar_t *rerun_sidecar_start(char *const argv[], char *err, size_t errlen);
/* The log writer whose events reach the sidecar. */
trial_log_t *rerun_sidecar_log(rerun_sidecar_t *s);
/* Ends the stream and waits for the sidecar; its exit status (0 = all forwarded). */
int rerun_sidecar_finish(rerun_sidecar_t *s);

#endif
