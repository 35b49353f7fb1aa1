/*
 * delay_line.h - the paper's disturbance: a delay of K ticks inserted between
 * the network and the motors.  The line always records the last
 * DELAY_MAX_TICKS commands, so when the delay switches on the motors
 * immediately receive the command of K ticks ago (no start-up transient
 * other than the delay itself).
 */
#ifndef HYQ_DELAY_LINE_H
#define HYQ_DELAY_LINE_H

#include <stdint.h>

#ifndef DELAY_MAX_TICKS
#define DELAY_MAX_TICKS 64
#endif
#define DELAY_WIDTH 16   /* HFE/KFE positions and speeds of the four legs */

typedef struct {
    float buf[DELAY_MAX_TICKS][DELAY_WIDTH];
    uint32_t head;       /* index of the newest entry */
    uint32_t filled;     /* entries written, saturating at DELAY_MAX_TICKS */
} delay_line_t;

void delay_line_init(delay_line_t *d);
/* Records x (DELAY_WIDTH values) and writes into out the value of `delay`
 * ticks ago (delay 0 = x itself; clamped to DELAY_MAX_TICKS - 1 and to what
 * has been recorded). */
void delay_line_step(delay_line_t *d, const float x[DELAY_WIDTH], uint32_t delay,
                     float out[DELAY_WIDTH]);

#endif
