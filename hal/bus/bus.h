/*
 * bus.h - the bus backends' shared inside (hal/bus/): their configuration,
 * their state and the steps each file of the folder provides.  The two
 * backends are one endpoint of the CAN protocol of hal/can/hyq.dbc on two
 * transports:
 *
 *   hal_can.c      can:IFACE, SocketCAN, to ./hyq_sim --bus=can:IFACE or the robot
 *   hal_vbus.c     vbus, the ODE HyQ's bus nodes in this process on an in-process bus
 *   bus_config.c   ARGS ("--hal=NAME:ARGS") into a hal_bus_config_t
 *   bus_connect.c  the start-up handshake (ARM until every node is ARMED; the keys)
 *   bus_tick.c     the tick endpoint: SYNC, the sensor frames, the valve frames
 *   bus_faults.c   the frame-level faults' hooks on every frame sent and received
 *   bus_stats.c    the nodes' heartbeats, the bus faults seen, health and statistics
 *   bus_backend.c  what both share from open to close (finish: SHUTDOWN, the final report)
 *
 * --bus-auth=KEYFILE (hal_config_t.bus_auth_keyfile, or auth=KEYFILE in
 * ARGS): every frame authenticated (CAN FD, truncated AES-CMAC,
 * hal/can/can_auth.h).  A handshake whose answers fail authentication, or
 * come authenticated when ours are not (or the other way round), ends
 * hal_open with a one-line message naming the fix (-EACCES).
 *
 * The clock is the tick number (k * HYQ_TICK_US), so the trial does not
 * depend on the wall clock; kernel time stamps measure the round trip.  No
 * ground truth over the bus: the controller's logs use the IMU height and
 * attitude.
 */
#ifndef HYQ_HAL_BUS_PRIV_H
#define HYQ_HAL_BUS_PRIV_H

#include <stdint.h>
#include <stdio.h>
#include <time.h>

#include "bus/can_sim_nodes.h"
#include "can/can_auth.h"
#include "can/can_frame_faults.h"
#include "can/can_transport.h"
#include "can/can_vbus.h"
#include "can/hyq_can_map.h"
#include "hal.h"
#include "hal_bus.h"
#include "hyq_timing.h"

/* The lock-step deadline is a liveness limit, not a real-time check: it only
 * decides when a tick stops waiting for a frame that may still come.  A real
 * robot answers within a millisecond; a VM under TCG on a loaded host stalls
 * for seconds (both processes stop, the clock runs on), and a trial must not
 * degrade because of that.  Real-time behaviour (round trip, rate, jitter) is
 * measured and reported (stats=PATH, make bench-hil), never judged here.
 * Pass timeout=MS for a tighter deadline on real hardware. */
#define BUS_DEFAULT_TIMEOUT_MS 10000
#define BUS_DEFAULT_CONNECT_MS 60000 /* = ./hyq_sim --start-timeout: the other end may start late */
#define BUS_ARM_RETRY_MS 250
#define BUS_DEFAULT_SPIN_US 0 /* measured in the TCG VM: sleeping beats spinning there */
/* SIM_LOST after this many ticks in a row without any frame from the nodes
 * (100 ms at 250 Hz; the bus up).  Over can:IFACE the first silent tick waits
 * timeout=MS (the liveness limit), the following ones timeout / BUS_LOST_TICKS
 * each but at most BUS_LOST_WAIT_MS: the peer has had its full chance, so a
 * dead simulator is reported in timeout + 2.4 s, not 2 x timeout. */
#define BUS_LOST_TICKS 25u
#define BUS_LOST_WAIT_MS 100

#define BUS_PATH_MAX 200
/* The most frames an attacker (--fault=replay, vbus inject=PATH) puts before
 * the controller in one place of one tick. */
#define BUS_ATTACK_PER_TICK 128

/* A bus backend's configuration: its ARGS, and what it takes from hal_config_t. */
typedef struct {
    char iface[32];                 /* can: the SocketCAN interface; vbus: "vbus" */
    int timeout_ms, connect_ms, spin_us;
    char stats_path[BUS_PATH_MAX];  /* stats=PATH ("": none) */
    char log_path[BUS_PATH_MAX];    /* vbus: log=PATH, every frame in candump -L format */
    char nodes_key[BUS_PATH_MAX];   /* vbus: nodes-key=KEYFILE|none ("": the controller's key) */
    char auth_keyfile[BUS_PATH_MAX];/* auth=KEYFILE or --bus-auth ("": the plain bus) */
    char inject_path[BUS_PATH_MAX]; /* vbus: inject=PATH, an attacker's frames (bus_inject.c) */
    uint32_t end_tick;              /* the trial's scheduled end (hal_config_t), told to the nodes */
    uint64_t seed;                  /* the injected faults' stream */
    const world_options_t *world;   /* vbus: the world its nodes simulate (read at open only) */
    void (*report)(const hal_bus_stats_t *stats, const char *stats_path);
} hal_bus_config_t;

/* vbus: inject=PATH, frames an attacker puts on the bus at given ticks (bus_inject.c). */
typedef struct {
    uint32_t tick;
    uint8_t before_sync;          /* 1: before this tick's SYNC (after the last valve commands), 0: right after it */
    hyq_can_frame_t f;
} bus_injected_t;

typedef struct {
    hal_bus_config_t cfg;
    can_transport_t tr;
    hyq_can_endpoint_t ep;
    uint32_t tick;
    uint32_t synced_tick;         /* the last SYNC sent (the nodes' clock); a bus-off leaves it behind */
    int have_synced;
    FILE *log;                    /* vbus: every frame, candump -L format (log=PATH) */
    /* vbus only: the bus and the simulated robot on its other end */
    can_vbus_t *vbus;
    can_transport_t peer;
    can_sim_nodes_t nodes;
    /* what the nodes report; their receive counters unwrapped from the
     * heartbeats' 28-bit StatCount */
    uint8_t node_state[HYQ_CAN_NUM_NODES], node_fault[HYQ_CAN_NUM_NODES];
    uint64_t node_stats[HYQ_CAN_NUM_NODES][HYQ_CAN_NUM_STAT_KINDS];
    uint32_t node_stat_wire[HYQ_CAN_NUM_NODES][HYQ_CAN_NUM_STAT_KINDS];
    uint32_t node_stat_seen[HYQ_CAN_NUM_NODES];   /* bit per kind: reported at least once */
    uint32_t node_stat_tick[HYQ_CAN_NUM_NODES][HYQ_CAN_NUM_STAT_KINDS]; /* our tick at that report */
    uint32_t heartbeats, ctrl_heartbeats;
    /* lock-step round trip SYNC sent -> last sensor frame received (kernel time stamps) */
    uint64_t rtt_n, rtt_sum_us, rtt_max_us;
    uint64_t timeouts;            /* ticks that ended at their deadline with frames missing */
    /* degraded operation */
    hyq_sensors_t last;           /* every sensor group's last received value */
    uint32_t silent_ticks;        /* ticks in a row without any frame */
    uint64_t ticks_degraded, ticks_silent;
    uint64_t ticks_caught_up;     /* SYNCs sent after a bus-off for the ticks the nodes missed */
    int bus_off, finished, sim_dead;
    hal_health_t faults;          /* only n_faults / faults[] and the bus states used: what was seen */
    can_bus_state_t own_state;    /* our CAN controller's state as last recorded */
    uint64_t error_frames;        /* the transport's error frames already fed to the detector */
    uint8_t node_bus_off[HYQ_CAN_NUM_NODES]; /* a node's heartbeat said BUS_OFF (recorded once) */
    /* injected faults (--fault=...), active between connect and shutdown */
    can_ff_t ff;
    int faults_on;
    hyq_can_frame_t dup_rx;
    int have_dup_rx;
    can_auth_t *auth, *nodes_auth; /* the controller's key; vbus: the in-process nodes' */
    /* replay, inject: the attacker's frames for the controller, read ahead of the bus */
    hyq_can_frame_t replay_rx[BUS_ATTACK_PER_TICK];
    int replay_n, replay_next;
    bus_injected_t *injected;     /* vbus inject=PATH: in tick order */
    size_t n_injected, next_injected;
} hal_bus_t;

/* What bus_recv found. */
typedef enum {
    BUS_RX_NONE = 0,    /* nothing waiting */
    BUS_RX_FRAME = 1,   /* a frame in *f */
    BUS_RX_DROPPED = 2, /* a frame arrived but the injector dropped it (its id is in *f) */
} bus_rx_t;

static inline uint64_t bus_wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

static inline uint64_t bus_mono_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

/* bus_config.c: ARGS (need_iface: can's leading IFACE) and hal_config_t into c; 0 or -EINVAL with a message. */
int bus_config_parse(hal_bus_config_t *c, const char *args, int need_iface, const hal_config_t *hc, char *err,
                     size_t errlen);

/* bus_backend.c: the endpoint's keys, the handshake; on failure b is freed (h->priv NULL). */
int bus_open_common(hal_t *h, hal_bus_t *b);
void bus_finish(hal_t *h);
void bus_close(hal_t *h);
int bus_inject(hal_t *h, const hal_fault_spec_t *f);

/* bus_connect.c: ARM, then wait until every node reports ARMED. */
int bus_connect(hal_t *h, hal_bus_t *b);

/* bus_tick.c: the tick endpoint's operations, and the frames waiting from earlier ticks. */
int bus_read_sensors(hal_t *h, hyq_sensors_t *out, uint64_t *now_us);
int bus_write_command(hal_t *h, const hyq_command_t *cmd);
void bus_drain(hal_bus_t *b, int act);
/* The SYNCs of the ticks the nodes missed (bus-off), one exchange each: 0 or -errno. */
int bus_catch_up(hal_t *h);

/* bus_faults.c: every frame through the injector (faults act from the second tick on). */
int bus_faulting(const hal_bus_t *b);
int bus_send_raw(hal_bus_t *b, const hyq_can_frame_t *f);
int bus_send(hal_bus_t *b, const hyq_can_frame_t *f);
/* A bus_rx_t, or -errno. */
int bus_recv(hal_bus_t *b, hyq_can_frame_t *f, uint64_t *ts);
/* Before this tick's SYNC: the replayed frames on the bus ahead of the genuine ones. */
void bus_replay_tick(hal_bus_t *b);

/* bus_inject.c (vbus inject=PATH): reads the attacker's frames (0 or
 * -EINVAL with a message); puts those of this tick's place (before_sync)
 * on the bus: to the nodes and ahead of the genuine ones to the controller. */
int bus_inject_load(hal_bus_t *b, char *err, size_t errlen);
void bus_inject_tick(hal_bus_t *b, uint32_t tick, int before_sync);

/* bus_stats.c */
void bus_fault(hal_bus_t *b, uint8_t code);
/* The name a node's reports are recorded under (hal_health_t), or NULL past the last node. */
const char *bus_node_name(unsigned node);
/* A bus state change of this end's CAN controller (node 0) or one a node reported. */
void bus_state_change(hal_bus_t *b, unsigned node, can_bus_state_t state, int plausible);
/* After a frame or an error frame: a change of our CAN controller's state
 * recorded, error frames into the detector. */
void bus_watch_transport(hal_bus_t *b);
/* This tick's frames were accepted: a bus-off claimed meanwhile cannot have
 * been true (a spoofed error frame): marked implausible, the detector trips. */
void bus_contradict_bus_off(hal_bus_t *b);
void bus_on_heartbeat(hal_bus_t *b, int idx, const hyq_can_frame_t *f);
int bus_health(hal_t *h, hal_health_t *out);
void bus_stats(const hal_bus_t *b, hal_bus_stats_t *out);

/* bus_checkpoint.c: vbus's state as checkpoint sections (hal.h). */
long bus_checkpoint_save(hal_t *h, uint8_t *buf, size_t len);
int bus_checkpoint_restore(hal_t *h, const uint8_t *buf, size_t len);

/* A bus backend's operations table: its name, help and open, and the operations both share
 * (HAL_BUS_OPS_FIELDS: the same as initialisers, for a table with more). */
#define HAL_BUS_OPS_FIELDS(NAME, HELP, OPEN)                                                               \
    .name = (NAME), .help = (HELP), .open = (OPEN), .read_sensors = bus_read_sensors,                      \
    .write_command = bus_write_command, .ground_truth = NULL, .inject = bus_inject, .finish = bus_finish,     \
    .close = bus_close, .health = bus_health
#define HAL_BUS_OPS(NAME, HELP, OPEN) { HAL_BUS_OPS_FIELDS(NAME, HELP, OPEN) }

/* hal_vbus.c: the in-process nodes answer what the controller sent; a frame into log=PATH. */
void vbus_pump(void *user);
void vbus_log_frame(hal_bus_t *b, const hyq_can_frame_t *f);

#endif
