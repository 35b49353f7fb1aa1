/*
 * trial.h - one run of hyq_ctrl: what main() builds from the options, runs
 * and reports, in that order.
 *
 *   trial_open    the controller, the HAL (with --fault decorators), the output
 *                 directory, the trial log with its options record, live LCM,
 *                 the Rerun sidecar
 *                 (trial.c)
 *   trial_run     the tick loop (tick_loop.c)
 *   trial_report  summary.json and the log's HYQ_SUMMARY, the closing line,
 *                 the figures; closes what trial_open opened (trial_summary.c)
 */
#ifndef HYQ_CTRL_TRIAL_H
#define HYQ_CTRL_TRIAL_H

#include <stdint.h>

#include "controller.h"
#include "hal.h"
#include "lcm_telemetry.h"
#include "options.h"
#include "pacer.h"
#include "rerun_sidecar.h"
#include "trial_log.h"
#include "trial_metrics.h"

typedef struct {
    const ctrl_options_t *opt;
    hyq_ctrl_t ctrl;                  /* large (the network's P matrix): keep trial_t in static storage */
    hal_t hal;
    trial_log_t *log;
    lcm_telemetry_t *tele;            /* NULL without --lcm-url */
    rerun_sidecar_t *rerun;           /* NULL without --rerun */
    trial_metrics_t metrics;
    /* what the tick loop did */
    uint64_t ticks;                   /* ticks run */
    int hal_error;                    /* the HAL's -errno that stopped the loop, 0 = none */
    double wall_s;                    /* the loop's wall time */
    double step_sum_us, step_max_us;  /* hyq_ctrl_step alone, wall clock */
    /* Where the loop's wall time went (summary.json "time_shares"): the
     * HAL (for --hal=ode the simulator: sensing, physics steps), the
     * controller step, the trial log (record, encode, write, live LCM), the
     * metrics.  Monotonic clock around each part of every tick (~20 ns a read). */
    double hal_s, ctrl_s, log_s, metrics_s;
    double cpu_s;                     /* the process's CPU time in the loop (user + system) */
    uint64_t overruns;                /* steps longer than a whole tick */
    pacer_t pacer;                    /* --realtime */
    /* checkpoints (trial_checkpoint.c) */
    uint64_t start_tick;              /* 0, or the tick a --resume goes on from */
    int resumed;                      /* the state (metrics too) came from a checkpoint */
    int next_checkpoint;              /* the next of opt->checkpoint_ticks to write */
    int checkpoint_failed;            /* one could not be written: the trial stopped there */
    trial_log_pos_t log_start;        /* the log just after its options record */
    char json[16384];                 /* the options record, then the summary */
} trial_t;

/* The ticks of the trial --duration asks for (the loop runs them unless it stops early). */
uint64_t trial_total_ticks(const ctrl_options_t *o);
typedef struct trial_resume trial_resume_t; /* trial_checkpoint.h */

/* 0, or 2 (bad input or an output that cannot be written: one line on
 * stderr).  resume: NULL, or the checkpoint --resume read. */
int  trial_open(trial_t *t, const ctrl_options_t *o, const trial_resume_t *resume);
void trial_run(trial_t *t);
/* The exit status: 0, or 1 (the HAL failed, summary.json not written). */
int  trial_report(trial_t *t);
void trial_close(trial_t *t);
/* The metrics' windows of the trial's options (tick_loop.c). */
void trial_start_metrics(const trial_t *t, trial_metrics_t *m);
/* mkdir -p: 0 or -1 (errno) (trial.c). */
int  trial_mkdir_p(const char *path);

#endif
