/*
 * world.c - the simulated world (see world.h): the defaults of its options and
 * the simulator they describe, for the ode backend, the bus nodes of vbus and
 * ./hyq_sim, and the test rigs.
 */
#include "world.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hyq_sim.h"
#include "hyq_timing.h"

void world_options_rig(world_options_t *o)
{
    memset(o, 0, sizeof(*o));
    o->seed = 1;
    o->physics_dt = 0.001;
    o->substeps = (int)lround(HYQ_TICK_S / o->physics_dt);  /* one control tick */
    o->torque_bandwidth_hz = 40.0;
    o->velocity_limits = 1;
    o->valve_watchdog_ticks = HYQ_MS_TO_TICKS(20); /* as the controller's own sensor watchdog */
    o->valve_safe_kd = 5.0;
}

void world_options_default(world_options_t *o)
{
    world_options_rig(o);
    o->urdf_path = "sim_bridge/model/hyq.urdf";
    o->grf_noise_std = 5.0;      /* N: load-cell noise, a few % of a stance force */
    o->encoder_noise_std = 0.0;  /* 80 000 cpr encoders: negligible */
    o->init_perturb = 0.01;      /* rad */
}

hyq_sim_t *world_create_sim(const world_options_t *w, char *err, size_t errlen)
{
    char e[256] = "";
    hyq_sim_t *sim = hyq_sim_create(w, e, sizeof(e));
    if (!sim)
        snprintf(err, errlen, "simulator: %s", e);
    return sim;
}

void world_sense(const hyq_sim_t *sim, hyq_sensors_t *out)
{
    hyq_sim_state_t st;
    hyq_sim_read(sim, &st);
    for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
        out->q[j] = (float)st.q[j];
        out->qd[j] = (float)st.qd[j];
        out->tau[j] = (float)st.tau_meas[j]; /* the bus carries no frame for it */
    }
    for (int i = 0; i < HYQ_NUM_LEGS; i++)
        out->grf[i] = (float)st.grf[i];
    for (int k = 0; k < 3; k++) {
        out->trunk_rpy[k] = (float)st.imu_rpy[k];     /* = ground truth unless an IMU model is on */
        out->trunk_omega[k] = (float)st.imu_omega[k];
    }
    out->trunk_z = (float)st.trunk_pos[2];
    out->trunk_zd = (float)st.trunk_vel[2];
    out->fresh = HYQ_FRESH_ALL;
}

void world_command(hyq_sim_t *sim, const hyq_command_t *cmd)
{
    double tau[HYQ_NUM_JOINTS];
    for (int j = 0; j < HYQ_NUM_JOINTS; j++)
        tau[j] = (double)cmd->tau[j];
    hyq_sim_set_torque(sim, tau);
}
