/* trot_start.h - the sensors of the robot at the trot generator's first
 * pose: its joint angles, the trunk at the trunk controller's height, 200 N on
 * each foot, every group fresh.  The controller tests' fake worlds start
 * from it. */
#ifndef HYQ_TEST_TROT_START_H
#define HYQ_TEST_TROT_START_H

#include <string.h>

#include "controller.h"
#include "trot_gen.h"

static inline void trot_start_sensors(hyq_sensors_t *s, const hyq_ctrl_config_t *cfg)
{
    memset(s, 0, sizeof(*s));
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &cfg->trot, cfg->dt);
    trot_gen_step(&g, &o);
    memcpy(s->q, o.q_d, sizeof(s->q));
    s->trunk_z = cfg->trunk.z_des;
    for (int i = 0; i < HYQ_NUM_LEGS; i++)
        s->grf[i] = 200.0f;
    s->fresh = HYQ_FRESH_ALL;
}

#endif
