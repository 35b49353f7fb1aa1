/*
 * trial_summary.h - the blocks of summary.json that describe faults and the
 * trial's schedule; the whole summary and the run's report is trial_report()
 * (trial.h), in trial_summary.c too.
 */
#ifndef HYQ_TRIAL_SUMMARY_H
#define HYQ_TRIAL_SUMMARY_H

#include "cli.h"
#include "hal.h"
#include "hal_fault.h"
#include "json_out.h"
#include "safety.h"
#include "trial_schedule.h"

extern const char *const TRIAL_PHASE_NAMES[3];   /* "train", "closing", "test" */

/* "faults": the controller's latched fault (empty list if none), and "safe_mode". */
void summary_controller_faults(json_out_t *j, const safety_t *s, double dt);
/* "hal_health": the world side's own faults and the bus counters. */
void summary_hal_health(json_out_t *j, const hal_health_t *hh, double dt);
/* "injected": what --fault did. */
void summary_injected(json_out_t *j, const hal_fault_counts_t *fc, const cli_list_t *specs);
/* "phases": [start, end] of each phase; empty for a target-mode run (s NULL). */
void summary_phases(json_out_t *j, const trial_schedule_t *s, double dt);

#endif
