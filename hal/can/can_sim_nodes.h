/*
 * can_sim_nodes.h - the simulated robot behind the bus: the ODE HyQ playing
 * every node except the controller (4 leg nodes with valves and encoders, the
 * load-cell hub, the trunk IMU).  Transport-free: feed it each received frame,
 * send what it returns.  Used in-process by --hal=vbus and by ./hyq_sim.
 *
 * Lock-step: SYNC(k) applies the valve commands received since SYNC(k-1),
 * advances the physics one control tick and answers with this tick's sensor
 * frames (SYNC(0): no step; a SYNC whose tick is neither the current nor the
 * next one is counted in tick_jumps and ignored).  Valves apply torque only while armed.  A leg
 * without a valid command holds the last one; after CAN_SIM_CMD_WATCHDOG
 * ticks it goes to zero torque and the node latches CMD_TIMEOUT (SAFE) until
 * the next ARM.
 */
#ifndef HYQ_CAN_SIM_NODES_H
#define HYQ_CAN_SIM_NODES_H

#include <stddef.h>
#include <stdint.h>

#include "hal.h"
#include "hyq_can_map.h"

#define CAN_SIM_CMD_WATCHDOG 5u       /* ticks (20 ms at 250 Hz) */
#define CAN_SIM_MAX_REPLY (HYQ_CAN_SENSOR_FRAMES + HYQ_CAN_NUM_NODES)

typedef struct hyq_sim hyq_sim_t;

typedef struct {
    hyq_sim_t *sim;
    hyq_can_endpoint_t ep;
    hyq_command_t cmd;                /* last valid torques */
    uint32_t cmd_legs;                /* legs with a command since the last SYNC */
    uint32_t missed[HYQ_NUM_LEGS];    /* consecutive ticks without one */
    uint32_t tick;                    /* control ticks simulated */
    int synced, armed, shutdown;
    uint8_t state[HYQ_CAN_NUM_NODES], fault[HYQ_CAN_NUM_NODES];
    uint64_t syncs, tick_jumps, missed_commands;
    int last_was_sync;                /* the last frame handled was a SYNC */
} can_sim_nodes_t;

/* Creates the simulator from the world options.  0 or -errno (message in err). */
int  can_sim_nodes_init(can_sim_nodes_t *n, const hal_world_options_t *w, char *err, size_t errlen);
void can_sim_nodes_free(can_sim_nodes_t *n);
/* Handles one received frame; writes at most CAN_SIM_MAX_REPLY frames into
 * out and returns how many to send. */
int  can_sim_nodes_on_frame(can_sim_nodes_t *n, const hyq_can_frame_t *in, hyq_can_frame_t *out);
/* Reads the simulator into the sensor struct, as hal_ode does. */
void can_sim_nodes_sense(const can_sim_nodes_t *n, hyq_sensors_t *s);

#endif
