/*
 * impedance.h - the paper's active-compliance law (eq. 1), per joint:
 *     tau_f = K_p (q_d - q) + K_d (qd_d - qd)
 * with a swing and a stance gain set (tau_ext is what the world adds).
 */
#ifndef HYQ_IMPEDANCE_H
#define HYQ_IMPEDANCE_H

#include <stdint.h>
#include "hyq_types.h"

typedef struct {
    float kp[HYQ_JOINTS_PER_LEG];   /* N m / rad, HAA, HFE, KFE */
    float kd[HYQ_JOINTS_PER_LEG];   /* N m s / rad */
} impedance_gains_t;

typedef struct {
    impedance_gains_t swing;
    impedance_gains_t stance;
} impedance_params_t;

void impedance_params_default(impedance_params_t *p);
void impedance_torque(const impedance_params_t *p, const uint8_t stance[HYQ_NUM_LEGS],
                      const float q_d[HYQ_NUM_JOINTS], const float qd_d[HYQ_NUM_JOINTS],
                      const float q[HYQ_NUM_JOINTS], const float qd[HYQ_NUM_JOINTS],
                      float tau[HYQ_NUM_JOINTS]);

#endif
