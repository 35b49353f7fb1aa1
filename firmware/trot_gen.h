/*
 * trot_gen.h - RCF-style trot generator: foot trajectories from time alone.
 * Diagonal pairs LF+RH (phase 0) and RF+LH (phase 0.5); stance = straight line
 * at body speed, swing = half ellipse of height step_height.  Foot targets are
 * turned into joint references by closed-form IK (leg_kinematics.h).
 */
#ifndef HYQ_TROT_GEN_H
#define HYQ_TROT_GEN_H

#include <stdint.h>
#include "hyq_types.h"

typedef struct {
    float freq_hz;        /* step frequency f_s */
    float duty;           /* duty factor D_f (stance share of a cycle) */
    float step_height;    /* H_s [m], the paper's 0.10 */
    float speed;          /* forward speed V_f [m/s]; step length = V_f D_f / f_s */
    float origin_x;       /* |x| of the nominal foot position from the trunk origin [m] */
    float origin_y;       /* |y| of it [m] */
    float origin_z;       /* z of it (negative, below the trunk) [m] */
    float ramp_s;         /* the step height and length ramp up over this time from t = 0 */
    float pse_threshold;  /* PSE: a foot is in stance while its target is below origin_z + this [m] */
} trot_params_t;

typedef struct {
    float foot_pos[HYQ_NUM_LEGS][3];    /* targets in the trunk frame [m] */
    float foot_vel[HYQ_NUM_LEGS][3];    /* [m/s] */
    float q_d[HYQ_NUM_JOINTS];          /* joint references [rad] */
    float qd_d[HYQ_NUM_JOINTS];         /* [rad/s] */
    float leg_phase[HYQ_NUM_LEGS];      /* s_i in [0, 1): stance for s < duty */
    uint8_t stance[HYQ_NUM_LEGS];       /* PSE: the desired gait pattern, thresholded */
} trot_output_t;

typedef struct {
    trot_params_t p;
    float dt;             /* control tick [s] */
    float phase;          /* gait clock in [0, 1), advanced by freq_hz * dt per tick */
    uint32_t ticks;       /* ticks since start (for the ramp); saturates, never wraps */
    float phase_comp;     /* Kahan compensation of the phase accumulator (rounding carried over) */
} trot_gen_t;

void trot_params_default(trot_params_t *p);
void trot_gen_init(trot_gen_t *g, const trot_params_t *p, float dt);
/* Computes the references of the current tick, then advances the clock. */
void trot_gen_step(trot_gen_t *g, trot_output_t *out);
/* Advances only the clock by one tick (what trot_gen_step does last). */
void trot_gen_advance(trot_gen_t *g);
/* Ramp factor in [0, 1] at the current tick (0 at t = 0, 1 after ramp_s). */
float trot_gen_ramp(const trot_gen_t *g);

#endif
