/*
 * world.c - the simulated world's options: their defaults, and the one
 * place they become a simulator configuration (used by the ode backend and
 * by the bus nodes of vbus and ./hyq_sim).
 */
#include "hal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hyq_sim.h"
#include "hyq_timing.h"

void hal_world_options_default(hal_world_options_t *o)
{
    memset(o, 0, sizeof(*o));
    o->urdf_path = "sim_bridge/model/hyq.urdf";
    o->seed = 1;
    o->physics_dt = 0.001;
    o->substeps = (int)lround(HYQ_TICK_S / o->physics_dt);  /* one control tick */
    o->treadmill_speed = 0.0;
    o->grf_noise_std = 5.0;      /* N: load-cell noise, a few % of a stance force */
    o->encoder_noise_std = 0.0;  /* 80 000 cpr encoders: negligible */
    o->torque_bandwidth_hz = 40.0;
    o->velocity_limits = 1;
    o->init_perturb = 0.01;      /* rad */
    o->valve_watchdog_ticks = HYQ_MS_TO_TICKS(20); /* as the controller's own sensor watchdog */
    o->valve_safe_kd = 5.0;
}

hyq_sim_t *hal_world_create_sim(const hal_world_options_t *w, char *err, size_t errlen)
{
    hyq_sim_config_t cfg = {
        .urdf_path = w->urdf_path,
        .seed = w->seed,
        .physics_dt = w->physics_dt,
        .substeps = w->substeps,
        .treadmill_speed = w->treadmill_speed,
        .grf_noise_std = w->grf_noise_std,
        .encoder_noise_std = w->encoder_noise_std,
        .torque_bandwidth_hz = w->torque_bandwidth_hz,
        .velocity_limits = w->velocity_limits,
        .init_perturb = w->init_perturb,
        .valve_watchdog_ticks = w->valve_watchdog_ticks,
        .valve_safe_kd = w->valve_safe_kd,
    };
    char e[256] = "";
    hyq_sim_t *sim = hyq_sim_create(&cfg, e, sizeof(e));
    if (!sim)
        snprintf(err, errlen, "simulator: %s", e);
    return sim;
}
