/*
 * hyq_can_map.h - the HyQ bus protocol in C: hyq_sensors_t / hyq_command_t
 * <-> frames, plus the receive checks every node applies.  Built on the code
 * cantools generates from hal/can/hyq.dbc (build/gen/can/hyq_can.[ch]) and
 * on build/gen/can/hyq_can_meta.h (data IDs, limits), so no number of the
 * protocol is written here.  Used by both ends: the controller's HAL backends
 * (hal/hal_can.c) and the simulated nodes (sim_bridge/bus/can_sim_nodes.c).
 * Firmware C: fixed memory, float32, caller-owned state.
 *
 * Receive rule: a frame is acted upon only if hyq_can_accept() returns an
 * index >= 0.  Unknown ids, wrong lengths, bad CRCs, repeated or stale
 * counters, and frames of a message whose wrong-counter bucket is full
 * (can_e2e.h) are counted in hyq_can_rx_stats_t and dropped; a counter that
 * jumped forward a little is accepted and the missing frames counted lost.
 */
#ifndef HYQ_CAN_MAP_H
#define HYQ_CAN_MAP_H

#include <stdint.h>

#include "can_e2e.h"
#include "can_frame.h"
#include "can/hyq_can.h"
#include "can/hyq_can_meta.h"
#include "hyq_types.h"

/* Node roles (bit masks of HYQ_CAN_NODE_*). */
#define HYQ_CAN_MASK_CTRL  (1u << HYQ_CAN_NODE_CTRL)
#define HYQ_CAN_MASK_NODES (((1u << HYQ_CAN_NUM_NODES) - 1u) & ~HYQ_CAN_MASK_CTRL)

/* Node states and arm requests: the DBC's value tables. */
#define HYQ_NODE_BOOT      HYQ_CAN_HEARTBEAT_CTRL_STATE_BOOT_CHOICE
#define HYQ_NODE_DISARMED  HYQ_CAN_HEARTBEAT_CTRL_STATE_DISARMED_CHOICE
#define HYQ_NODE_ARMED     HYQ_CAN_HEARTBEAT_CTRL_STATE_ARMED_CHOICE
#define HYQ_NODE_SAFE      HYQ_CAN_HEARTBEAT_CTRL_STATE_SAFE_CHOICE
#define HYQ_NODE_SHUTDOWN  HYQ_CAN_HEARTBEAT_CTRL_STATE_SHUTDOWN_CHOICE
#define HYQ_ARM_DISARM     HYQ_CAN_ARM_REQUEST_DISARM_CHOICE
#define HYQ_ARM_ARM        HYQ_CAN_ARM_REQUEST_ARM_CHOICE
#define HYQ_ARM_SHUTDOWN   HYQ_CAN_ARM_REQUEST_SHUTDOWN_CHOICE

/* Heartbeats: 10 Hz, node n sends in the ticks with tick % 25 == n, so no
 * tick carries more than one heartbeat (bus load, docs/can_protocol.md). */
#define HYQ_CAN_HEARTBEAT_TICKS 25u

/* Sensor frames answering one SYNC: 4 ENC_POS, 4 ENC_VEL, LOADCELLS,
 * IMU_ATT, IMU_RATE, TRUNK_HEIGHT. */
#define HYQ_CAN_SENSOR_FRAMES 12
#define HYQ_CAN_SENSOR_ALL    ((1u << HYQ_CAN_SENSOR_FRAMES) - 1u)

typedef enum {
    HYQ_CAN_REJ_UNKNOWN_ID = -1,   /* id not in the DBC, or an extended/RTR/error frame */
    HYQ_CAN_REJ_BAD_LENGTH = -2,   /* DLC differs from the DBC */
    HYQ_CAN_REJ_BAD_CRC = -3,
    HYQ_CAN_REJ_REPEATED = -4,     /* stale: the same counter again */
    HYQ_CAN_REJ_SEQUENCE = -5,     /* the counter jumped (frames lost) */
    HYQ_CAN_REJ_NOT_MINE = -6,     /* a valid frame addressed to other nodes: ignored, not an error */
    HYQ_CAN_REJ_COUNTER_ERRORS = -7, /* the message's wrong-counter bucket is full (FRAME_ERRORS) */
} hyq_can_reject_t;

typedef struct {
    uint32_t accepted;
    uint32_t unknown_id;
    uint32_t bad_length;
    uint32_t bad_crc;
    uint32_t repeated;
    uint32_t wrong_sequence;       /* counter out of the forward window: stale */
    uint32_t counter_errors;       /* refused while the wrong-counter bucket was full */
    uint32_t lost;                 /* frames missing according to the counters */
    uint32_t ignored;              /* HYQ_CAN_REJ_NOT_MINE */
} hyq_can_rx_stats_t;

/* E2E state of one end of the bus (the controller, or the set of nodes). */
typedef struct {
    uint32_t node_mask;            /* which nodes this end plays */
    uint8_t tx_counter[HYQ_CAN_NUM_MESSAGES];
    hyq_e2e_rx_t rx[HYQ_CAN_NUM_MESSAGES];
    hyq_can_rx_stats_t stats;
} hyq_can_endpoint_t;

void hyq_can_endpoint_init(hyq_can_endpoint_t *ep, uint32_t node_mask);
/* Frames rejected for a protocol error (not counting NOT_MINE). */
uint32_t hyq_can_rejected(const hyq_can_rx_stats_t *s);

/* Index of the DBC message with this id, or -1. */
int hyq_can_msg_index(uint32_t id);
const char *hyq_can_msg_name(int idx);
uint32_t hyq_can_msg_id(int idx);

/* Checks a received frame (id, length, CRC, counter) and counts the outcome.
 * Returns the message index (>= 0: act on it) or a hyq_can_reject_t. */
int hyq_can_accept(hyq_can_endpoint_t *ep, const hyq_can_frame_t *f);

/* ---- senders: pack, clamp to the DBC range, counter + CRC ---- */
void hyq_can_make_sync(hyq_can_endpoint_t *ep, uint32_t tick, hyq_can_frame_t *f);
void hyq_can_make_arm(hyq_can_endpoint_t *ep, uint8_t request, hyq_can_frame_t *f);
/* node = HYQ_CAN_NODE_*; rejected saturates at 255. */
void hyq_can_make_heartbeat(hyq_can_endpoint_t *ep, unsigned node, uint8_t state, uint8_t fault,
                            uint32_t rejected, hyq_can_frame_t *f);
/* One VALVE_CMD frame per leg.  Non-finite torques are sent as 0. */
void hyq_can_make_command(hyq_can_endpoint_t *ep, const hyq_command_t *c, hyq_can_frame_t out[HYQ_NUM_LEGS]);
/* The HYQ_CAN_SENSOR_FRAMES answer to a SYNC.  Non-finite values are sent as 0. */
void hyq_can_make_sensors(hyq_can_endpoint_t *ep, const hyq_sensors_t *s,
                          hyq_can_frame_t out[HYQ_CAN_SENSOR_FRAMES]);

/* ---- receivers: call only with an index hyq_can_accept() returned ---- */
/* Sensor frame -> its fields of *s.  Returns its bit in HYQ_CAN_SENSOR_ALL, 0 if
 * idx is not a sensor frame. */
uint32_t hyq_can_read_sensor(int idx, const hyq_can_frame_t *f, hyq_sensors_t *s);
/* HYQ_FRESH_* bits of a mask of received sensor frames. */
uint32_t hyq_can_sensor_fresh(uint32_t mask);
/* VALVE_CMD -> the leg's three torques; returns the leg, or -1. */
int hyq_can_read_command(int idx, const hyq_can_frame_t *f, hyq_command_t *c);
int hyq_can_read_sync(int idx, const hyq_can_frame_t *f, uint32_t *tick);
int hyq_can_read_arm(int idx, const hyq_can_frame_t *f, uint8_t *request);
/* Returns the sending node, or -1. */
int hyq_can_read_heartbeat(int idx, const hyq_can_frame_t *f, uint8_t *state, uint8_t *fault, uint8_t *rejected);

#endif
