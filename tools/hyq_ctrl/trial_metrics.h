/*
 * trial_metrics.h - what summary.json reports about a trial, computed online
 * tick by tick (no sample storage): falls, NRMSE per phase, the trot
 * frequency measured from the foot forces, the phase drift of the
 * network's front-foot heights against the target's.
 */
#ifndef HYQ_TRIAL_METRICS_H
#define HYQ_TRIAL_METRICS_H

#include <stdint.h>
#include "controller.h"

#define CONTACT_ON_N  60.0       /* foot-force contact detection, with hysteresis */
#define CONTACT_OFF_N 30.0

typedef struct {
    double dt, target_freq_hz;
    /* NRMSE: squared error sums per phase, the target range of training. */
    double sq[3];
    uint64_t n[3];
    double y_lo, y_hi;            /* target range during training */
    double y_lo_all, y_hi_all;    /* ... and over the whole trial */
    /* Trot frequency: contact onsets per foot inside [freq_t0, freq_t1). */
    double freq_t0, freq_t1;
    int contact[HYQ_NUM_LEGS], onsets[HYQ_NUM_LEGS];
    double first_onset[HYQ_NUM_LEGS], last_onset[HYQ_NUM_LEGS];
    uint64_t window_ticks, unloaded_ticks[HYQ_NUM_LEGS]; /* feet off the ground (GRF < CONTACT_OFF_N) */
    /* Phase drift: one-period DFT windows of the front feet's heights. */
    double drift_t0, drift_t1;
    uint32_t win_len, win_n;
    double acc_pred[2][2], acc_tgt[2][2];    /* [foot][re, im] */
    int windows;
    double phase_first[2], phase_last[2];
    /* Falls: the firmware's criterion (safety_params_t), on ground truth. */
    double fall_min_height, fall_max_tilt;
    int fell;
    double fall_time_s;
} trial_metrics_t;

/* freq window: where the gait frequency is measured; drift window: where the
 * phase drift is measured (empty when the network never drives). */
void metrics_init(trial_metrics_t *m, double dt, double target_freq_hz, double freq_t0, double freq_t1,
                  double drift_t0, double drift_t1);
/* Returns 1 on the tick the robot is detected to have fallen. */
int  metrics_tick(trial_metrics_t *m, double t, const hyq_ctrl_telemetry_t *tel, int net_ran,
                  const float grf[HYQ_NUM_LEGS], const double trunk_pos[3], const double trunk_rpy[3]);
/* NAN where there is nothing to report. */
double metrics_nrmse(const trial_metrics_t *m, int phase);
double metrics_freq_hz(const trial_metrics_t *m);
double metrics_phase_drift_rad(const trial_metrics_t *m);
/* Share of the frequency window the feet spend unloaded (a trot with duty
 * factor D gives about 1 - D; a robot that only shifts its weight gives ~0). */
double metrics_swing_fraction(const trial_metrics_t *m);

#endif
