/*
 * hal_ode.c - HAL backend "ode": the ODE-simulated HyQ in this process, in
 * lock-step with the controller (one write_command = one control tick of
 * physics).  Deterministic: the same world options give the same trial.
 * ARGS: none (the world is hal_config_t.world, built from the command line).
 */
#include "hal.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fault_codes.h"
#include "hyq_sim.h"
#include "hal_checkpoint.h"
#include "hyq_timing.h"
#include "world.h"

typedef struct {
    hyq_sim_t *sim;
    uint64_t tick;
    int64_t first_trip_tick;      /* the valve watchdog's first trip, -1 = none yet */
} hal_ode_t;

static int ode_open(hal_t *h, const char *args, const hal_config_t *cfg)
{
    if (args && *args) {
        snprintf(h->error, sizeof(h->error), "--hal=ode takes no arguments (got '%s')", args);
        return -EINVAL;
    }
    if (cfg->bus_auth_keyfile) {
        snprintf(h->error, sizeof(h->error), "--bus-auth needs a bus backend (--hal=vbus or --hal=can:IFACE): ode has no bus");
        return -EINVAL;
    }
    if (!cfg->world) {
        snprintf(h->error, sizeof(h->error), "--hal=ode builds the simulated world: it needs the world's options");
        return -EINVAL;
    }
    hal_ode_t *self = calloc(1, sizeof(*self));
    if (!self) {
        snprintf(h->error, sizeof(h->error), "out of memory");
        return -ENOMEM;
    }
    self->sim = world_create_sim(cfg->world, h->error, sizeof(h->error));
    if (!self->sim) {
        free(self);
        return -EINVAL;
    }
    self->first_trip_tick = -1;
    h->priv = self;
    return 0;
}

static int ode_read_sensors(hal_t *h, hyq_sensors_t *out, uint64_t *now_us)
{
    hal_ode_t *self = h->priv;
    world_sense(self->sim, out);
    *now_us = self->tick * HYQ_TICK_US;
    return 0;
}

static int ode_write_command(hal_t *h, const hyq_command_t *cmd)
{
    hal_ode_t *self = h->priv;
    if (cmd) /* NULL: the command was lost; the valves keep the last one */
        world_command(self->sim, cmd);
    hyq_sim_step_tick(self->sim);
    if (self->first_trip_tick < 0) {
        hyq_sim_state_t st;
        hyq_sim_read(self->sim, &st);
        if (st.valve_timeouts > 0)
            self->first_trip_tick = (int64_t)self->tick;
    }
    self->tick++;
    return 0;
}

static int ode_health(hal_t *h, hal_health_t *out)
{
    hal_ode_t *self = h->priv;
    hyq_sim_state_t st;
    hyq_sim_read(self->sim, &st);
    memset(out, 0, sizeof(*out));
    out->valve_timeouts = st.valve_timeouts;
    for (int l = 0; l < HYQ_SIM_FEET; l++) {
        out->foot_slip_m += st.foot_slip_m[l];
        out->foot_stance_s += st.foot_stance_s[l];
    }
    if (self->first_trip_tick >= 0) {
        out->faults[0].code = HYQ_FAULT_CMD_TIMEOUT;
        out->faults[0].tick = (uint32_t)self->first_trip_tick;
        out->n_faults = 1;
    }
    return 0;
}

static int ode_ground_truth(hal_t *h, double pos[3], double rpy[3])
{
    hal_ode_t *self = h->priv;
    hyq_sim_state_t st;
    hyq_sim_read(self->sim, &st);
    memcpy(pos, st.trunk_pos, sizeof(st.trunk_pos));
    memcpy(rpy, st.trunk_rpy, sizeof(st.trunk_rpy));
    return 0;
}

static int ode_actuator_limited(hal_t *h, uint16_t *mask)
{
    const hal_ode_t *self = h->priv;
    *mask = hyq_sim_limited_mask(self->sim);
    return 0;
}

static int ode_push(hal_t *h, const double f_world[3])
{
    hal_ode_t *self = h->priv;
    hyq_sim_set_trunk_force(self->sim, f_world);
    return 0;
}

/* The checkpoint: the simulator's section, then this backend's own (its tick
 * counter, the first trip it saw). */
static void ode_state_io(ckpt_io_t *io, void *state)
{
    hal_ode_t *self = state;
    ckpt_io_u64(io, &self->tick, 1);
    uint64_t trip = (uint64_t)self->first_trip_tick;
    ckpt_io_u64(io, &trip, 1);
    if (io->mode == CKPT_IO_READ)
        self->first_trip_tick = (int64_t)trip;
}

static long ode_checkpoint_save(hal_t *h, uint8_t *buf, size_t len)
{
    hal_ode_t *self = h->priv;
    return hal_sim_checkpoint_save(h, self->sim, ode_state_io, self, buf, len);
}

static int ode_checkpoint_restore(hal_t *h, const uint8_t *buf, size_t len)
{
    hal_ode_t *self = h->priv;
    hal_ode_t own = *self;   /* the backend stays as it is if either section is refused */
    if (hal_sim_checkpoint_restore(h, self->sim, ode_state_io, &own, buf, len) != 0)
        return -EINVAL;
    *self = own;
    return 0;
}

static void ode_close(hal_t *h)
{
    hal_ode_t *self = h->priv;
    if (self) {
        hyq_sim_destroy(self->sim);
        free(self);
    }
    h->priv = NULL;
}

const hal_ops_t hal_ode_ops = {
    .name = "ode",
    .help = "the ODE-simulated HyQ in this process, lock-step, deterministic",
    .caps = HAL_CAP_JOINT_TORQUE | HAL_CAP_IMU_MODEL,
    .open = ode_open,
    .read_sensors = ode_read_sensors,
    .write_command = ode_write_command,
    .ground_truth = ode_ground_truth,
    .actuator_limited = ode_actuator_limited,
    .push = ode_push,
    .close = ode_close,
    .health = ode_health,
    .checkpoint_save = ode_checkpoint_save,
    .checkpoint_restore = ode_checkpoint_restore,
};
