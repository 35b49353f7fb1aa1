/*
 * elm_test_synth.h - synthetic trot data for the ELM tests: the vertical GRFs
 * of a trot (diagonal pairs LF+RH and RF+LH alternating, duty 0.6, ~0-400 N
 * half-sine loads, a little deterministic noise) and 16 targets that are
 * smooth periodic functions of the gait phase (HFE/KFE positions around
 * HyQ-like offsets and their exact time derivatives).
 * Test-only: header-only so each test binary stays self-contained.
 */
#ifndef ELM_TEST_SYNTH_H
#define ELM_TEST_SYNTH_H

#include <math.h>
#include <stdint.h>

#include "hyq_timing.h"

#define SYNTH_PI       3.14159265358979323846
#define SYNTH_TICK_HZ  ((double)HYQ_TICK_HZ)
#define SYNTH_GAIT_HZ  1.6
#define SYNTH_DUTY     0.6
#define SYNTH_PEAK_N   400.0

/* Gait phase offset of each leg (LF, RF, LH, RH): diagonal pairs in antiphase. */
static const double synth_leg_offset[4] = {0.0, 0.5, 0.5, 0.0};
/* Mean HFE / KFE positions per leg [rad] (front legs knee-backward, hind knee-forward). */
static const double synth_hfe_mean[4] = {0.8, 0.8, -0.8, -0.8};
static const double synth_kfe_mean[4] = {-1.55, -1.55, 1.6, 1.6};

static inline double synth_noise(uint32_t *s)
{
    /* xorshift32 -> [-1, 1): reproducible, independent of the firmware RNG. */
    *s ^= *s << 13; *s ^= *s >> 17; *s ^= *s << 5;
    return (double)(*s >> 8) / 8388608.0 - 1.0;
}

/* Tick k -> 4 GRFs [N] and 16 targets (order of elm.h).  noise_n: GRF noise amplitude [N]. */
static inline void synth_trot(long k, double noise_n, uint32_t *noise_state,
                              float grf[4], float y[16])
{
    const double t = (double)k / SYNTH_TICK_HZ;
    const double w = 2.0 * SYNTH_PI * SYNTH_GAIT_HZ;
    for (int leg = 0; leg < 4; leg++) {
        double ph = fmod(SYNTH_GAIT_HZ * t + synth_leg_offset[leg], 1.0);
        double load = ph < SYNTH_DUTY ? SYNTH_PEAK_N * sin(SYNTH_PI * ph / SYNTH_DUTY) : 0.0;
        if (noise_state)
            load += noise_n * synth_noise(noise_state);
        grf[leg] = (float)load;
        double a = w * (t + synth_leg_offset[leg] / SYNTH_GAIT_HZ);
        double sgn = leg < 2 ? 1.0 : -1.0;
        double hfe = synth_hfe_mean[leg] + sgn * (0.15 * sin(a) + 0.03 * cos(2.0 * a));
        double kfe = synth_kfe_mean[leg] - sgn * (0.2 * sin(a + 1.0) + 0.05 * sin(2.0 * a));
        double hfe_d = sgn * w * (0.15 * cos(a) - 0.06 * sin(2.0 * a));
        double kfe_d = -sgn * w * (0.2 * cos(a + 1.0) + 0.1 * cos(2.0 * a));
        y[2 * leg] = (float)hfe;
        y[2 * leg + 1] = (float)kfe;
        y[8 + 2 * leg] = (float)hfe_d;
        y[8 + 2 * leg + 1] = (float)kfe_d;
    }
}

/* NRMSE as in docs/reference/paper.md §9.10: one RMSE over all channels and samples,
 * divided by the overall range (max - min over targets and predictions). */
typedef struct { double se, lo, hi; long n; } synth_nrmse_t;

static inline void synth_nrmse_add(synth_nrmse_t *m, const float *y, const float *yhat, int ch)
{
    if (m->n == 0) { m->lo = INFINITY; m->hi = -INFINITY; m->se = 0.0; }
    for (int i = 0; i < ch; i++) {
        double d = (double)y[i] - (double)yhat[i];
        m->se += d * d;
        if (y[i] < m->lo) m->lo = y[i];
        if (y[i] > m->hi) m->hi = y[i];
        if (yhat[i] < m->lo) m->lo = yhat[i];
        if (yhat[i] > m->hi) m->hi = yhat[i];
    }
    m->n += ch;
}

static inline double synth_nrmse(const synth_nrmse_t *m)
{
    return m->n ? sqrt(m->se / (double)m->n) / (m->hi - m->lo) : NAN;
}

#endif
