/*
 * hyq_ctrl - runs the HyQ controller against a HAL backend for one trial.
 *
 *   ./hyq_ctrl --hal=ode                      the paper's trial (train/closing/test, PSE)
 *   ./hyq_ctrl --hal=ode --mode=target        the reference controller only
 *   ./hyq_ctrl --checkpoint-at=159 --out=a    ... and its state at 159 s in a/t159.000.ckpt
 *   ./hyq_ctrl --resume=a/t159.000.ckpt --delay-ticks=20 --out=b   the same trial, another disturbance
 *
 * Writes DIR/summary.json and DIR/trial.lcmlog (an LCM event log), and the
 * figures unless --no-plots.  Bad input: one line on stderr, exit status 2.
 */
#include "options.h"
#include "program.h"
#include "trial.h"
#include "trial_checkpoint.h"

int main(int argc, char **argv)
{
    static ctrl_options_t opt; /* its option table points into it */
    const int rc = ctrl_options_parse(&opt, argc, argv);
    if (rc != 0)
        return rc == 1 ? 0 : 2;
    trial_resume_t *resume = NULL;
    if (opt.resume_path && !(resume = trial_resume_open(&opt, argc, argv)))
        return 2;
    static trial_t trial;      /* the controller is large: static storage, not the stack */
    if (trial_open(&trial, &opt, resume) != 0)
        return 2;
    program_catch_signals();
    trial_run(&trial);
    const int rc_report = trial_report(&trial);
    trial_resume_free(resume);   /* the options point into its arguments until here */
    return trial.checkpoint_failed ? 2 : rc_report;
}
