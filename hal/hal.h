/*
 * hal.h - the only door between the firmware and the world.
 *
 * A backend is a const table of operations (Zephyr style) plus a private state
 * block.  The host program picks one at run time from "--hal=NAME[:ARGS]".
 * The loop, once per control tick:
 *
 *     hal_read_sensors(h, &sensors, &now_us);   // lock-step: waits for this tick's data
 *     hyq_ctrl_step(&ctrl, &sensors, now_us, &cmd);
 *     hal_write_command(h, &cmd);               // lock-step: the world advances one tick
 *
 * Every operation returns 0 on success or a negative errno.  Callers use the
 * hal_*() wrappers below, never the table: an optional operation a backend
 * does not have is answered there, with -ENOTSUP.
 */
#ifndef HYQ_HAL_H
#define HYQ_HAL_H

#include <errno.h>
#include <stddef.h>
#include <stdint.h>
#include "hyq_types.h"

/* The simulated world's options (sim_bridge/world.h): what a simulator-backed
 * backend builds (ode, vbus). */
typedef struct world_options world_options_t;

typedef struct hal hal_t;
typedef struct hal_fault_spec hal_fault_spec_t; /* hal_fault.h */
typedef struct hal_bus_stats hal_bus_stats_t;   /* hal_bus.h */

/* What the program gives every backend when it opens one; each backend reads
 * what concerns it and parses its own ARGS ("--hal=NAME:ARGS") into its own
 * configuration.  The control tick is HYQ_TICK_HZ (hyq_timing.h) for all. */
typedef struct {
    const world_options_t *world;  /* ode, vbus: the simulated world they build (the others ignore it) */
    uint64_t seed;                 /* the trial's seed: the bus backends' injected faults draw from it */
    const char *bus_auth_keyfile;  /* --bus-auth: the bus backends' key file (ARGS auth=KEYFILE too); NULL: none */
    uint32_t end_tick;             /* the tick the trial is scheduled to end at (0: open-ended); a bus
                                      backend tells the nodes, who take a SHUTDOWN from then on at once */
    /* Optional: a bus backend's statistics when it finishes, for the program
     * to write (stats=PATH, or NULL; the HAL writes no JSON).  NULL: none. */
    void (*bus_report)(const hal_bus_stats_t *stats, const char *stats_path);
} hal_config_t;

/* What the world side reports about itself (summary.json "hal_health"): the
 * valve watchdog's trips and the bus faults, each with the tick it was first
 * seen (CMD_TIMEOUT, BUS_OFF, FRAME_ERRORS, SIM_LOST, ...: fault_codes.h) and,
 * when a node reported it rather than this end seeing it, that node's name. */
#define HAL_HEALTH_MAX_FAULTS 16
#define HAL_HEALTH_MAX_RX 16
#define HAL_HEALTH_MAX_BUS_STATES 16
typedef struct {
    int n_faults;
    struct {
        uint8_t code;
        uint32_t tick;
        const char *reported_by;  /* NULL: seen here; else the node whose heartbeat said so */
    } faults[HAL_HEALTH_MAX_FAULTS]; /* in the order seen */
    /* bus backends (n_rx > 0) only: every frame authenticated (--bus-auth), and the CAN
     * controllers' states */
    int bus_authenticated;
    /* every change of a CAN controller's state (error-active, -warning,
     * -passive, bus-off), in order, the first HAL_HEALTH_MAX_BUS_STATES */
    int n_bus_states;
    struct {
        uint32_t tick;
        const char *state;        /* can_bus_state_name() */
        const char *source;       /* "controller" (this end's CAN controller) or the node that reported it */
        int plausible;            /* 0: what the traffic showed contradicts it (a spoofed error frame) */
    } bus_states[HAL_HEALTH_MAX_BUS_STATES];
    int64_t valve_timeouts;       /* trips of the valve watchdog; -1 = not known here */
    /* bus backends only (0 otherwise) */
    uint64_t frames_rejected, frames_lost; /* both ends together */
    /* every received frame by outcome (accepted, and each cause of
     * rejection), at the controller's end and at the nodes' (as they report) */
    int n_rx;
    struct { const char *name; uint64_t ctrl, nodes; } rx[HAL_HEALTH_MAX_RX];
    uint64_t ticks_degraded;      /* ticks that went on without every sensor frame */
    uint64_t ticks_silent;        /* ticks without any frame (bus up) */
    uint64_t frames_corrupted, frames_dropped, frames_duplicated, busoff_ticks, frames_replayed; /* injected */
    /* The world's ground truth of foot slip where the backend has it (--hal=ode):
     * horizontal slip summed over the feet while they touch the ground [m], and
     * their summed contact time [s] (0: not known). */
    double foot_slip_m, foot_stance_s;
} hal_health_t;

/* hal_ops_t.caps: what a backend's sensors provide beyond the DBC's frames. */
#define HAL_CAP_JOINT_TORQUE (1u << 0)  /* hyq_sensors_t.tau is measured */
#define HAL_CAP_IMU_MODEL    (1u << 1)  /* the world's IMU noise and bias reach the trunk fields */

typedef struct {
    const char *name;
    const char *help;             /* one line: what ARGS means */
    uint32_t caps;                /* HAL_CAP_* bits (0: the DBC's sensors only) */
    int  (*open)(hal_t *h, const char *args, const hal_config_t *cfg);
    int  (*read_sensors)(hal_t *h, hyq_sensors_t *out, uint64_t *now_us);
    /* cmd == NULL: this tick's command was lost on the way (fault injection);
     * the world still advances one tick and the valves keep their last command. */
    int  (*write_command)(hal_t *h, const hyq_command_t *cmd);
    /* Optional (NULL if unsupported).  Ground truth for logs and fall detection. */
    int  (*ground_truth)(hal_t *h, double trunk_pos[3], double trunk_rpy[3]);
    /* Optional, ground truth too.  The joints whose actuator could not give
     * its command in the physics of the last tick (the simulator's actuator
     * model: torque or flow limit): bit j for joint j.  The bus backends have
     * none, vbus either: it stands for the robot, whose bus carries no such
     * signal (as it carries no ground truth). */
    int  (*actuator_limited)(hal_t *h, uint16_t *mask);
    /* Optional.  External force on the trunk, world axes [N], until changed (tau_ext). */
    int  (*push)(hal_t *h, const double f_world[3]);
    /* Optional.  Faults only the backend can make (frame corruption, bus-off,
     * killing the simulator process; drop and dup at the frame level): 0, or
     * -ENOTSUP (h->error may say why). */
    int  (*inject)(hal_t *h, const hal_fault_spec_t *fault);
    /* Optional.  The trial is over: the world side stops (over the bus:
     * SHUTDOWN) and the backend gathers its final counts for health();
     * close() follows (and finishes first when this was not called). */
    void (*finish)(hal_t *h);
    void (*close)(hal_t *h);
    /* Optional.  The world side's own faults and counters so far. */
    int  (*health)(hal_t *h, hal_health_t *out);
    /* Optional.  The backend's complete state between two ticks (the
     * simulator's and its own), as checkpoint sections (sim_bridge/checkpoint.h,
     * docs/checkpoints.md).  save: the bytes into buf (len of room; buf NULL:
     * nothing written) and their number, or -errno with h->error; restore,
     * into a backend opened with the same configuration: 0, or -errno with
     * h->error and the backend unchanged. */
    long (*checkpoint_save)(hal_t *h, uint8_t *buf, size_t len);
    int  (*checkpoint_restore)(hal_t *h, const uint8_t *buf, size_t len);
} hal_ops_t;

struct hal {
    const hal_ops_t *ops;
    void *priv;                   /* backend state, owned by the backend */
    char error[256];              /* last error message, for the user */
};

/* Looks NAME up, opens it with ARGS and cfg.  Returns 0, -ENOENT (unknown
 * name) or the backend's error; h->error says why. */
int  hal_open(hal_t *h, const char *spec, const hal_config_t *cfg);
void hal_close(hal_t *h);
/* Writes "name: help" lines of every backend into buf. */
void hal_list(char *buf, size_t len);

/* ---- the operations, for every caller (programs, tests, the fault decorator) */
static inline int hal_read_sensors(hal_t *h, hyq_sensors_t *s, uint64_t *now_us)
{ return h->ops->read_sensors(h, s, now_us); }
static inline int hal_write_command(hal_t *h, const hyq_command_t *c)
{ return h->ops->write_command(h, c); }
/* Optional: -ENOTSUP (and the outputs untouched) where the backend has none. */
static inline int hal_ground_truth(hal_t *h, double trunk_pos[3], double trunk_rpy[3])
{ return h->ops->ground_truth ? h->ops->ground_truth(h, trunk_pos, trunk_rpy) : -ENOTSUP; }
static inline int hal_actuator_limited(hal_t *h, uint16_t *mask)
{ return h->ops->actuator_limited ? h->ops->actuator_limited(h, mask) : -ENOTSUP; }
static inline int hal_push(hal_t *h, const double f_world[3])
{ return h->ops->push ? h->ops->push(h, f_world) : -ENOTSUP; }
static inline int hal_inject(hal_t *h, const hal_fault_spec_t *fault)
{ return h->ops->inject ? h->ops->inject(h, fault) : -ENOTSUP; }
static inline int hal_health(hal_t *h, hal_health_t *out)
{ return h->ops->health ? h->ops->health(h, out) : -ENOTSUP; }

/* Optional: -ENOTSUP (h->error says so) where the backend cannot be checkpointed. */
long hal_checkpoint_save(hal_t *h, uint8_t *buf, size_t len);
int  hal_checkpoint_restore(hal_t *h, const uint8_t *buf, size_t len);

/* Whether the open backend has an optional operation or sensor (to refuse an
 * option before the trial starts rather than fail in it). */
typedef enum {
    HAL_OP_GROUND_TRUTH, HAL_OP_PUSH, HAL_OP_INJECT, HAL_OP_HEALTH,
    HAL_OP_JOINT_TORQUE, HAL_OP_IMU_MODEL  /* sensors beyond the DBC's frames: hal_ops_t.caps */
} hal_op_t;
static inline int hal_supports(const hal_t *h, hal_op_t op)
{
    switch (op) {
    case HAL_OP_GROUND_TRUTH: return h->ops->ground_truth != NULL;
    case HAL_OP_PUSH: return h->ops->push != NULL;
    case HAL_OP_INJECT: return h->ops->inject != NULL;
    case HAL_OP_HEALTH: return h->ops->health != NULL;
    case HAL_OP_JOINT_TORQUE: return (h->ops->caps & HAL_CAP_JOINT_TORQUE) != 0;
    case HAL_OP_IMU_MODEL: return (h->ops->caps & HAL_CAP_IMU_MODEL) != 0;
    }
    return 0;
}
static inline const char *hal_name(const hal_t *h) { return h->ops->name; }
/* The registry's backends that have an optional operation, as "--hal=a or
 * --hal=b" (for messages: the list is never typed by hand). */
void hal_backends_with(hal_op_t op, char *buf, size_t len);
/* Optional: the trial is over (over the bus: SHUTDOWN, the nodes' final counts). */
static inline void hal_finish(hal_t *h)
{ if (h->ops && h->ops->finish) h->ops->finish(h); }

#endif
