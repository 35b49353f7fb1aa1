/*
 * pacer.h - hyq_ctrl --realtime: holds each control tick back until its time
 * on the wall clock (t0 + k * period, CLOCK_MONOTONIC), so live viewers
 * (lcm-spy, lcm-logger) see a robot-like 250 Hz stream whatever the backend.
 * It only ever sleeps between ticks: the trial is the same, bit for bit.
 */
#ifndef HYQ_PACER_H
#define HYQ_PACER_H

#include <stdint.h>

typedef struct {
    double t0, period;        /* s */
    uint64_t late;            /* ticks that ended after their deadline (the backend was too slow) */
    double max_late_s;
} pacer_t;

void pacer_start(pacer_t *p, double period_s);
/* After `ticks` ticks: sleeps until t0 + ticks * period (at once if already past). */
void pacer_wait(pacer_t *p, uint64_t ticks);

#endif
