/*
 * eva_tick.c - the harness of Frama-C EVA's run-time error analysis of the
 * control tick (make prove, test/verify/prove.sh; docs/verification.md).
 *
 * The controller as a trial configures it (hyq_ctrl_config_default: the
 * paper's schedule, the network of elm_config_default), initialised once,
 * then ticked any number of times with sensors anywhere in the domain the HAL
 * guarantees: finite values in physical ranges, stated as the preconditions
 * of hal_tick below.  EVA takes every tick count at once (the loop is
 * widened), and both stance estimators (cfg.stance is either).  Not a
 * program: only Frama-C reads it.
 */
#include <stdint.h>
#include "__fc_builtin.h"
#include "controller.h"

#define HAL_PI        3.14159265f
#define HAL_QD_MAX    30.0f     /* rad/s: 2.5x the URDF's velocity limit */
#define HAL_GRF_MAX   3000.0f   /* N: over three times the robot's weight on one foot */
#define HAL_OMEGA_MAX 20.0f     /* rad/s */
#define HAL_Z_MAX     1.5f      /* m */
#define HAL_ZD_MAX    10.0f     /* m/s */
#define HAL_TAU_MAX   300.0f    /* N m: twice the joint effort */

static hyq_ctrl_t ctrl;

/*@ predicate in_range(real v, real lo, real hi) = \is_finite((float)v) && lo <= v <= hi;
    predicate hal_domain(hyq_sensors_t *s) =
      (\forall integer j; 0 <= j < HYQ_NUM_JOINTS ==>
          in_range(s->q[j], -HAL_PI, HAL_PI) && in_range(s->qd[j], -HAL_QD_MAX, HAL_QD_MAX) &&
          in_range(s->tau[j], -HAL_TAU_MAX, HAL_TAU_MAX)) &&
      (\forall integer l; 0 <= l < HYQ_NUM_LEGS ==> in_range(s->grf[l], 0.0, HAL_GRF_MAX)) &&
      (\forall integer k; 0 <= k < 3 ==>
          in_range(s->trunk_rpy[k], -HAL_PI, HAL_PI) &&
          in_range(s->trunk_omega[k], -HAL_OMEGA_MAX, HAL_OMEGA_MAX)) &&
      in_range(s->trunk_z, 0.0, HAL_Z_MAX) && in_range(s->trunk_zd, -HAL_ZD_MAX, HAL_ZD_MAX) &&
      s->fresh <= HYQ_FRESH_ALL;
 */

/* One tick as the HAL drives it. */
/*@ requires \valid(c) && \valid_read(s) && \valid(cmd) && hal_domain(s);
 */
static void hal_tick(hyq_ctrl_t *c, const hyq_sensors_t *s, uint64_t now_us, hyq_command_t *cmd)
{
    hyq_ctrl_step(c, s, now_us, cmd);
}

static float any(float lo, float hi)
{
    return Frama_C_float_interval(lo, hi);
}

static void read_sensors(hyq_sensors_t *s)
{
    for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
        s->q[j] = any(-HAL_PI, HAL_PI);
        s->qd[j] = any(-HAL_QD_MAX, HAL_QD_MAX);
        s->tau[j] = any(-HAL_TAU_MAX, HAL_TAU_MAX);
    }
    for (int l = 0; l < HYQ_NUM_LEGS; l++) {
        s->grf[l] = any(0.0f, HAL_GRF_MAX);
    }
    for (int k = 0; k < 3; k++) {
        s->trunk_rpy[k] = any(-HAL_PI, HAL_PI);
        s->trunk_omega[k] = any(-HAL_OMEGA_MAX, HAL_OMEGA_MAX);
    }
    s->trunk_z = any(0.0f, HAL_Z_MAX);
    s->trunk_zd = any(-HAL_ZD_MAX, HAL_ZD_MAX);
    s->fresh = (uint32_t)Frama_C_interval(0, (int)HYQ_FRESH_ALL);
}

int main(void)
{
    hyq_ctrl_config_t cfg;
    hyq_ctrl_config_default(&cfg);
    cfg.stance = (Frama_C_interval(0, 1) == 0) ? CTRL_STANCE_PSE : CTRL_STANCE_RSE;
    if (hyq_ctrl_init(&ctrl, &cfg) != 0) {
        return 1;
    }
    uint64_t now_us = 0u;
    /* The ring indices' bounds as thresholds for EVA's widening (it would
     * otherwise jump to INT_MAX and, having no narrowing, stay there): hints
     * only, every access is still checked.  8 is rse_params_default's window
     * (a wrong hint costs precision, never soundness). */
    //@ widen_hints ctrl.rse.head, 7, (int)(RSE_MAX_WINDOW - 1);
    //@ widen_hints ctrl.rse.count, 8, (int)RSE_MAX_WINDOW;
    //@ widen_hints ctrl.nrmse_head, (unsigned)(CTRL_NRMSE_MAX_WINDOW - 1);
    //@ widen_hints ctrl.nrmse_count, (unsigned)CTRL_NRMSE_MAX_WINDOW;
    //@ widen_hints ctrl.delay.head, (unsigned)(DELAY_MAX_TICKS - 1);
    //@ widen_hints ctrl.delay.filled, (unsigned)DELAY_MAX_TICKS;
    while (Frama_C_interval(0, 1) != 0) {
        hyq_sensors_t s;
        hyq_command_t cmd;
        read_sensors(&s);
        hal_tick(&ctrl, &s, now_us, &cmd);
        now_us += 4000u;
    }
    return 0;
}
