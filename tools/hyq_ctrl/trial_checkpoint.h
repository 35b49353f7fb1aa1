/*
 * trial_checkpoint.h - a trial's checkpoints (docs/checkpoints.md, "The
 * program"): --checkpoint-at writes, before the tick of each time, one file
 * of sections
 *
 *   TRIA  the trial's own: the tick, the arguments that decide the trial,
 *         the metrics so far, where the log stands (its file, the bytes of
 *         its events so far and their SHA-256, the event count)
 *   CTRL  the controller (sim_bridge/ctrl_checkpoint.h)
 *   ...   the HAL backend's sections: the simulator and the backend's own
 *
 * --resume=FILE goes on from there with the checkpoint's arguments followed by
 * the command line's; an option may differ only if it acts from the
 * checkpoint's tick on (its row's acts_from), in both runs.  The resumed
 * trial's log is its own options record followed by the events of the
 * checkpoint's log, copied; so the resumed log and summary are those of the
 * uninterrupted trial with the same options, bit for bit.
 */
#ifndef HYQ_CTRL_TRIAL_CHECKPOINT_H
#define HYQ_CTRL_TRIAL_CHECKPOINT_H

#include "trial.h"

/* --resume: reads the checkpoint; o re-parsed as its arguments followed by
 * argv's, and checked against them.  NULL after one line on stderr (bad input:
 * exit 2).  Freed by trial_resume_free. */
trial_resume_t *trial_resume_open(ctrl_options_t *o, int argc, char **argv);
void trial_resume_free(trial_resume_t *r);
/* The configuration the checkpoint's controller was initialised with. */
const hyq_ctrl_config_t *trial_resume_config(const trial_resume_t *r);
/* trial_open's part, after the outputs opened: the controller, the HAL, the
 * log and the metrics from the checkpoint.  0, or 2 after one line. */
int trial_resume_state(trial_t *t, const trial_resume_t *r);
/* The tick loop's, before `tick`: the checkpoint file.  0, or -1 after one line. */
int trial_checkpoint_write(trial_t *t, uint64_t tick);

#endif
