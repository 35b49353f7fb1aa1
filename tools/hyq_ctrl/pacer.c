/* pacer.c - wall-clock pacing of the control loop (see pacer.h). */
#include "pacer.h"

#include <errno.h>
#include <math.h>
#include <time.h>

static double mono_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

void pacer_start(pacer_t *p, double period_s)
{
    p->t0 = mono_s();
    p->period = period_s;
    p->late = 0;
    p->max_late_s = 0.0;
}

void pacer_wait(pacer_t *p, uint64_t ticks)
{
    const double deadline = p->t0 + (double)ticks * p->period, now = mono_s();
    if (now >= deadline) {
        if (now - deadline > p->period) { /* more than a tick behind */
            p->late++;
            if (now - deadline > p->max_late_s)
                p->max_late_s = now - deadline;
        }
        return;
    }
    struct timespec ts = { (time_t)deadline, (long)((deadline - floor(deadline)) * 1e9) };
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, NULL) == EINTR) {
    }
}
