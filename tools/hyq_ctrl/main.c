/*
 * hyq_ctrl - runs the HyQ controller against a HAL backend for one trial.
 *
 *   ./hyq_ctrl --hal=ode                      the paper's trial (train/closing/test, PSE)
 *   ./hyq_ctrl --hal=ode --mode=target        the reference controller only
 *
 * Writes DIR/summary.json and DIR/trial.lcmlog (an LCM event log), and the
 * figures unless --no-plots.  Bad input: one line on stderr, exit status 2.
 */
#include "options.h"
#include "program.h"
#include "trial.h"

int main(int argc, char **argv)
{
    static ctrl_options_t opt; /* its option table points into it */
    const int rc = ctrl_options_parse(&opt, argc, argv);
    if (rc != 0)
        return rc == 1 ? 0 : 2;
    static trial_t trial;      /* the controller is large: static storage, not the stack */
    if (trial_open(&trial, &opt) != 0)
        return 2;
    program_catch_signals();
    trial_run(&trial);
    return trial_report(&trial);
}
