/*
 * hal_can.c - HAL backends that reach the robot through the CAN protocol of
 * hal/can/hyq.dbc:
 *
 *   can:IFACE[,timeout=MS][,connect=MS][,spin=US][,stats=PATH]
 *        SocketCAN (e.g. can:vcan0) with ./hyq_sim --bus=can:IFACE, or the
 *        robot, on the other end.
 *   vbus[:stats=PATH][,log=PATH][,nodes-key=KEYFILE|none]
 *        the same frames over an in-process virtual bus to the ODE HyQ
 *        (sim_bridge/bus/can_sim_nodes.c): every ordinary trial exercises the codec
 *        and the E2E checks, deterministically, and gives bit for bit the
 *        trial a two-process run over vcan gives.  nodes-key: the in-process
 *        nodes use another key than --bus-auth's, or none (to test the
 *        start-up checks).
 *
 * --bus-auth=KEYFILE (world->bus_auth_keyfile): every frame authenticated
 * (CAN FD, truncated AES-CMAC, hal/can/can_auth.h).  A start-up handshake
 * whose answers fail authentication, or come authenticated when ours are not
 * (or the other way round), ends hal_open with a one-line message naming the
 * fix (-EACCES).
 *
 * One tick: read_sensors sends SYNC(k) and waits (lock-step, with a timeout)
 * for the 12 sensor frames; write_command sends the 4 valve frames.  A tick
 * whose frames did not all arrive valid goes on with the groups that did (the
 * rest not fresh: the firmware's watchdog decides); it does not wait for a
 * frame that arrived rejected.  SIM_LOST only after BUS_LOST_TICKS ticks in a
 * row without any frame.  Frame-level faults (--fault=corrupt|drop|dup|busoff,
 * and kill-sim on vbus) are injected here, on both directions
 * (can/can_frame_faults.h).  The clock
 * is the tick number (k * 4 ms), so the trial does not depend on the wall
 * clock; kernel time stamps measure the round trip.  No ground truth over the
 * bus: the controller's logs use the IMU height and attitude.
 */
#include "hal.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "can/can_auth.h"
#include "can/can_frame_faults.h"
#include "can/can_stats.h"
#include "bus/can_sim_nodes.h"
#include "can/can_transport.h"
#include "can/can_vbus.h"
#include "can/hyq_can_map.h"
#include "fault_codes.h"
#include "hal_fault.h"
#include "hyq_sim.h"
#include "json_out.h"

/* The lock-step deadline is a liveness limit, not a real-time check: it only
 * decides when a tick stops waiting for a frame that may still come.  A real
 * robot answers within a millisecond; a VM under TCG on a loaded host stalls
 * for seconds (both processes stop, the clock runs on), and a trial must not
 * degrade because of that.  Real-time behaviour (round trip, rate, jitter) is
 * measured and reported (stats=PATH, make bench-hil), never judged here.
 * Pass timeout=MS for a tighter deadline on real hardware. */
#define DEFAULT_TIMEOUT_MS 10000
#define DEFAULT_CONNECT_MS 60000 /* = ./hyq_sim --start-timeout: the other end may start late */
#define ARM_RETRY_MS 250
#define DEFAULT_SPIN_US 0 /* measured in the TCG VM: sleeping beats spinning there */
/* SIM_LOST after this many ticks in a row without any frame from the nodes
 * (100 ms at 250 Hz; the bus up).  Over can:IFACE the first silent tick waits
 * timeout=MS (the liveness limit), the following ones timeout / BUS_LOST_TICKS
 * each but at most BUS_LOST_WAIT_MS: the peer has had its full chance, so a
 * dead simulator is reported in timeout + 2.4 s, not 2 x timeout. */
#define BUS_LOST_TICKS 25u
#define BUS_LOST_WAIT_MS 100

typedef struct {
    can_transport_t tr;
    hyq_can_endpoint_t ep;
    uint32_t tick;
    uint64_t tick_us;
    int timeout_ms, connect_ms, spin_us;
    char stats_path[200];
    FILE *log;                    /* vbus: every frame, candump -L format (log=PATH) */
    char iface[32];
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
    uint32_t heartbeats, ctrl_heartbeats;
    /* lock-step round trip SYNC sent -> last sensor frame received (kernel time stamps) */
    uint64_t rtt_n, rtt_sum_us, rtt_max_us;
    uint64_t timeouts;            /* ticks that ended at their deadline with frames missing */
    /* degraded operation */
    hyq_sensors_t last;           /* every sensor group's last received value */
    uint32_t silent_ticks;        /* ticks in a row without any frame */
    uint64_t ticks_degraded, ticks_silent;
    int bus_off, finished, sim_dead;
    hal_health_t faults;          /* only n_faults / faults[] used: the bus faults seen */
    /* injected faults (--fault=...), active between connect and shutdown */
    can_ff_t ff;
    int faults_on;
    hyq_can_frame_t dup_rx;
    int have_dup_rx;
    can_auth_t *auth, *nodes_auth; /* --bus-auth; vbus: the in-process nodes' key */
    char nodes_key[200];           /* vbus: nodes-key=KEYFILE|none ("": --bus-auth's) */
    /* replay: the attacker's frames for the controller, read ahead of the bus */
    hyq_can_frame_t replay_rx[2 * HYQ_CAN_NUM_MESSAGES];
    int replay_n, replay_next;
} hal_bus_t;

/* Injected faults act from the second tick on: the controller starts from
 * one complete sensor set, as the struct-level faults (hal_fault.c) do. */
static int faulting(const hal_bus_t *b) { return b->faults_on && b->tick > 0; }

/* Records a bus fault (CMD_TIMEOUT, BUS_OFF, FRAME_ERRORS, SIM_LOST) the first time it is seen. */
static void bus_fault(hal_bus_t *b, uint8_t code)
{
    hal_health_t *hl = &b->faults;
    for (int i = 0; i < hl->n_faults; i++)
        if (hl->faults[i].code == code)
            return;
    if (hl->n_faults < HAL_HEALTH_MAX_FAULTS) {
        hl->faults[hl->n_faults].code = code;
        hl->faults[hl->n_faults].tick = b->tick;
        hl->n_faults++;
    }
}

static uint64_t wall_us(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_REALTIME, &ts);
    return (uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u;
}

static uint64_t mono_ms(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

/* One candump -L line: "(sec.usec) vbus ID#DATA" (CAN FD: "ID##FLAGS DATA",
 * FLAGS a hex digit, 1 = bit-rate switch), virtual time. */
static void log_frame(hal_bus_t *b, const hyq_can_frame_t *f)
{
    if (!b->log)
        return;
    const uint64_t t = b->vbus->now_us;
    fprintf(b->log, "(%llu.%06llu) vbus %03X#", (unsigned long long)(t / 1000000u), (unsigned long long)(t % 1000000u),
            (unsigned)(f->id & HYQ_CAN_SFF_MASK));
    if (f->flags & HYQ_CAN_FLAG_FD)
        fprintf(b->log, "#%X", (f->flags & HYQ_CAN_FLAG_BRS) ? 1u : 0u);
    for (unsigned i = 0; i < f->len; i++)
        fprintf(b->log, "%02X", f->data[i]);
    fputc('\n', b->log);
}

/* Sends, retrying while the transmit queue is full (bounded by the timeout). */
static int bus_send_raw(hal_bus_t *b, const hyq_can_frame_t *f)
{
    const uint64_t end = mono_ms() + (uint64_t)b->timeout_ms;
    for (;;) {
        int rc = can_send(&b->tr, f);
        if (rc == 0 && b->vbus)
            log_frame(b, f);
        if (rc == 0)
            can_ff_record(&b->ff, b->tick, f);
        if (rc != -EAGAIN)
            return rc;
        if (b->vbus || mono_ms() > end)
            return -ETIMEDOUT;
        struct timespec nap = { 0, 100000 };
        nanosleep(&nap, NULL);
    }
}

/* Sends through the fault injector: a bus-off controller sends nothing; a
 * frame may be dropped, corrupted or sent twice. */
static int bus_send(hal_bus_t *b, const hyq_can_frame_t *f)
{
    if (!faulting(b))
        return bus_send_raw(b, f);
    if (can_ff_bus_off(&b->ff, b->tick)) {
        b->ff.counts.busoff_frames++;
        return 0;
    }
    hyq_can_frame_t g = *f;
    const int copies = can_ff_filter(&b->ff, &g);
    for (int i = 0; i < copies; i++) {
        int rc = bus_send_raw(b, &g);
        if (rc != 0)
            return rc;
    }
    return 0;
}

/* Receives through the fault injector: 1 = a frame, 0 = none waiting,
 * 2 = a frame arrived but the injector dropped it (its id is in *f), -errno. */
static int bus_recv(hal_bus_t *b, hyq_can_frame_t *f, uint64_t *ts)
{
    if (b->replay_next < b->replay_n) { /* an attacker's frames were on the bus first */
        *f = b->replay_rx[b->replay_next++];
        *ts = 0;
        return 1;
    }
    if (b->have_dup_rx) {
        *f = b->dup_rx;
        b->have_dup_rx = 0;
        return 1;
    }
    int r = can_recv(&b->tr, f, ts);
    if (r == 1)
        can_ff_record(&b->ff, b->tick, f);
    if (r != 1 || !faulting(b))
        return r;
    const int copies = can_ff_filter(&b->ff, f);
    if (copies == 2) {
        b->dup_rx = *f;
        b->have_dup_rx = 1;
    }
    return copies == 0 ? 2 : 1;
}

/* The vbus pump: the simulated nodes handle what the controller sent
 * (a killed simulator takes it and answers nothing). */
static void nodes_pump(void *user)
{
    hal_bus_t *b = user;
    hyq_can_frame_t f, out[CAN_SIM_MAX_REPLY];
    uint64_t ts;
    b->sim_dead |= faulting(b) && can_ff_sim_dead(&b->ff, b->tick); /* and stays dead, SHUTDOWN too */
    while (can_recv(&b->peer, &f, &ts) == 1) {
        if (b->sim_dead)
            continue;
        const int n = can_sim_nodes_on_frame(&b->nodes, &f, out);
        for (int i = 0; i < n; i++)
            if (can_send(&b->peer, &out[i]) == 0)
                log_frame(b, &out[i]);
    }
}

static void on_heartbeat(hal_bus_t *b, int idx, const hyq_can_frame_t *f)
{
    uint8_t st, fault, kind;
    uint32_t count;
    const int node = hyq_can_read_heartbeat(idx, f, &st, &fault, &kind, &count);
    if (node > 0 && node < (int)HYQ_CAN_NUM_NODES) {
        b->node_state[node] = st;
        b->node_fault[node] = fault;
        b->heartbeats++;
        if (kind < HYQ_CAN_NUM_STAT_KINDS) { /* counters only grow: the difference mod 2^28 */
            const uint32_t prev = (b->node_stat_seen[node] >> kind) & 1u ? b->node_stat_wire[node][kind] : 0u;
            b->node_stats[node][kind] += (uint32_t)((count - prev) % HYQ_CAN_STAT_COUNT_MOD);
            b->node_stat_wire[node][kind] = count;
            b->node_stat_seen[node] |= 1u << kind;
        }
        if (fault != HYQ_FAULT_NONE)
            bus_fault(b, fault); /* e.g. the valve watchdog's CMD_TIMEOUT, the nodes' FRAME_FLOOD */
    }
}

/* A receive counter of the nodes: the largest any node reported (in the
 * simulator one receiver plays all six, so they agree). */
static uint64_t nodes_stat(const hal_bus_t *b, unsigned kind)
{
    uint64_t v = 0;
    for (unsigned n = 1; n < HYQ_CAN_NUM_NODES; n++)
        v = b->node_stats[n][kind] > v ? b->node_stats[n][kind] : v;
    return v;
}

static uint64_t nodes_rejected(const hal_bus_t *b)
{
    hyq_can_rx_stats_t s;
    memset(&s, 0, sizeof(s));
#define NODE_STAT(value, NAME, field) s.field = nodes_stat(b, value);
    HYQ_CAN_STAT_KINDS(NODE_STAT)
#undef NODE_STAT
    return hyq_can_rejected(&s);
}

/* The start-up handshake's verdict on the nodes' frames that were refused:
 * authenticated where ours are not, plain where ours are, or failing our MAC.
 * 0 while nothing says the two ends disagree. */
static int auth_mismatch(hal_t *h, hal_bus_t *b, unsigned other_form, unsigned bad_mac, unsigned good)
{
    if (good || (other_form < 2u && bad_mac < 2u)) /* (the nodes' answer to a bad ARM: all six heartbeats) */
        return 0;
    if (other_form >= 2u && b->auth)
        snprintf(h->error, sizeof(h->error),
                 "the nodes do not authenticate their frames: start ./hyq_sim with the same --bus-auth=KEYFILE");
    else if (other_form >= 2u)
        snprintf(h->error, sizeof(h->error),
                 "the nodes authenticate their frames (CAN FD with a MAC): give hyq_ctrl the same --bus-auth=KEYFILE");
    else
        snprintf(h->error, sizeof(h->error),
                 "the nodes' frames fail authentication (bad MAC): the two ends use different --bus-auth keys");
    return -EACCES;
}

/* ARM, then wait until every node reports ARMED (re-sending ARM meanwhile). */
static int bus_connect(hal_t *h, hal_bus_t *b)
{
    const uint64_t end = mono_ms() + (uint64_t)b->connect_ms;
    uint64_t next_arm = 0;
    unsigned other_form = 0, bad_mac = 0, good = 0;
    int rc;
    for (;;) {
        int armed = 1;
        for (unsigned n = 1; n < HYQ_CAN_NUM_NODES; n++)
            armed &= b->node_state[n] == HYQ_NODE_ARMED;
        if (armed)
            return 0;
        const uint64_t now = mono_ms();
        if (now > end) {
            snprintf(h->error, sizeof(h->error),
                     "no answer from the robot's nodes on %s within %d ms (is ./hyq_sim --bus=can:%s running?) "
                     "[fault %d SIM_LOST]",
                     b->iface, b->connect_ms, b->iface, HYQ_FAULT_SIM_LOST);
            return -ETIMEDOUT;
        }
        if (now >= next_arm) {
            hyq_can_frame_t f;
            hyq_can_make_arm(&b->ep, HYQ_ARM_ARM, b->tick, &f);
            rc = bus_send(b, &f);
            if (rc == -EINVAL && b->auth && !b->tr.fd_capable) {
                snprintf(h->error, sizeof(h->error),
                         "--bus-auth sends CAN FD frames and %s carries classic CAN only: ip link set %s mtu 72",
                         b->iface, b->iface);
                return -EINVAL;
            }
            if (rc != 0) {
                snprintf(h->error, sizeof(h->error), "send ARM: %s", strerror(-rc));
                return rc;
            }
            next_arm = now + ARM_RETRY_MS;
        }
        hyq_can_frame_t f;
        uint64_t ts;
        int r = can_recv(&b->tr, &f, &ts);
        if (r < 0) {
            snprintf(h->error, sizeof(h->error), "receive: %s", strerror(-r));
            return r;
        }
        if (r == 0) {
            if (can_wait(&b->tr, 20) == 0 && b->vbus) {
                snprintf(h->error, sizeof(h->error), "the in-process nodes did not answer ARM");
                return -EIO;
            }
            continue;
        }
        const hyq_can_form_t form = hyq_can_frame_form(&f);
        const uint64_t macs = b->ep.stats.bad_mac;
        const int idx = hyq_can_accept(&b->ep, &f);
        const int from_node = form != HYQ_CAN_FORM_OTHER && hyq_can_msg_sender(hyq_can_msg_index(f.id)) != HYQ_CAN_NODE_CTRL;
        if (idx >= 0) {
            good++;
            on_heartbeat(b, idx, &f);
        } else if (from_node && form == (b->auth ? HYQ_CAN_FORM_PLAIN : HYQ_CAN_FORM_SECURED)) {
            other_form++;
        } else if (b->ep.stats.bad_mac > macs) {
            bad_mac++;
        }
        if ((rc = auth_mismatch(h, b, other_form, bad_mac, good)) != 0)
            return rc;
    }
}

static int parse_args(hal_t *h, hal_bus_t *b, const char *args, int need_iface)
{
    b->timeout_ms = DEFAULT_TIMEOUT_MS;
    b->connect_ms = DEFAULT_CONNECT_MS;
    b->spin_us = DEFAULT_SPIN_US;
    char buf[256];
    snprintf(buf, sizeof(buf), "%s", args ? args : "");
    int first = 1;
    for (char *save = NULL, *tok = strtok_r(buf, ",", &save); tok; tok = strtok_r(NULL, ",", &save), first = 0) {
        char *eq = strchr(tok, '=');
        if (!eq && first && need_iface) {
            snprintf(b->iface, sizeof(b->iface), "%s", tok);
            continue;
        }
        if (!eq) {
            snprintf(h->error, sizeof(h->error), "bad argument '%s' (expected KEY=VALUE)", tok);
            return -EINVAL;
        }
        *eq = '\0';
        const char *v = eq + 1;
        char *endp;
        if (!strcmp(tok, "timeout") || !strcmp(tok, "connect")) {
            long ms = strtol(v, &endp, 10);
            if (*endp || ms <= 0 || ms > 3600000) {
                snprintf(h->error, sizeof(h->error), "%s=%s: expected milliseconds", tok, v);
                return -EINVAL;
            }
            *(tok[0] == 't' ? &b->timeout_ms : &b->connect_ms) = (int)ms;
        } else if (!strcmp(tok, "spin")) {
            long us = strtol(v, &endp, 10);
            if (*endp || us < 0 || us > 1000000) {
                snprintf(h->error, sizeof(h->error), "spin=%s: expected microseconds", v);
                return -EINVAL;
            }
            b->spin_us = (int)us;
        } else if (!strcmp(tok, "log") && !need_iface) {
            b->log = fopen(v, "w");
            if (!b->log) {
                snprintf(h->error, sizeof(h->error), "log=%s: %s", v, strerror(errno));
                return -EINVAL;
            }
        } else if (!strcmp(tok, "stats")) {
            snprintf(b->stats_path, sizeof(b->stats_path), "%s", v);
        } else if (!strcmp(tok, "nodes-key") && !need_iface && *v) {
            snprintf(b->nodes_key, sizeof(b->nodes_key), "%s", v);
        } else {
            snprintf(h->error, sizeof(h->error),
                     "unknown argument '%s' (known: timeout, connect, spin, stats; vbus: log, nodes-key)", tok);
            return -EINVAL;
        }
    }
    if (need_iface && !b->iface[0]) {
        snprintf(h->error, sizeof(h->error), "expected an interface: --hal=can:IFACE, e.g. can:vcan0");
        return -EINVAL;
    }
    return 0;
}

static void bus_close(hal_t *h);

/* --bus-auth: the controller's key (and on vbus the nodes'); 0 or -EINVAL. */
static int open_keys(hal_t *h, hal_bus_t *b, const world_options_t *w)
{
    if (w->bus_auth_keyfile && !(b->auth = can_auth_open(w->bus_auth_keyfile, h->error, sizeof(h->error))))
        return -EINVAL;
    if (!b->vbus)
        return 0;
    const char *nodes_file = !b->nodes_key[0] ? w->bus_auth_keyfile : strcmp(b->nodes_key, "none") ? b->nodes_key : NULL;
    if (nodes_file && !(b->nodes_auth = can_auth_open(nodes_file, h->error, sizeof(h->error))))
        return -EINVAL;
    hyq_can_endpoint_set_auth(&b->nodes.ep, can_auth_mac(b->nodes_auth));
    return 0;
}

static int open_common(hal_t *h, hal_bus_t *b, const world_options_t *w)
{
    hyq_can_endpoint_init(&b->ep, HYQ_CAN_MASK_CTRL);
    b->tick_us = (uint64_t)(w->physics_dt * w->substeps * 1e6 + 0.5);
    can_ff_init(&b->ff, w->seed);
    h->priv = b;
    int rc = open_keys(h, b, w);
    if (rc == 0) {
        hyq_can_endpoint_set_auth(&b->ep, can_auth_mac(b->auth));
        rc = bus_connect(h, b);
    }
    if (rc != 0) {
        b->finished = rc == -EACCES || !b->auth != !w->bus_auth_keyfile; /* no SHUTDOWN the nodes refuse anyway */
        bus_close(h); /* frees b */
        h->priv = NULL;
        return rc;
    }
    b->faults_on = 1; /* the connect handshake itself is never faulted */
    return 0;
}

static int can_open(hal_t *h, const char *args, const world_options_t *w)
{
    hal_bus_t *b = calloc(1, sizeof(*b));
    if (!b) {
        snprintf(h->error, sizeof(h->error), "out of memory");
        return -ENOMEM;
    }
    int rc = parse_args(h, b, args, 1);
    if (rc == 0)
        rc = can_socketcan_open(&b->tr, b->iface, h->error, sizeof(h->error));
    b->tr.spin_us = b->spin_us;
    if (rc != 0) {
        free(b);
        return rc;
    }
    return open_common(h, b, w);
}

static int vbus_open(hal_t *h, const char *args, const world_options_t *w)
{
    hal_bus_t *b = calloc(1, sizeof(*b));
    can_vbus_t *bus = calloc(1, sizeof(*bus));
    if (!b || !bus) {
        free(b);
        free(bus);
        snprintf(h->error, sizeof(h->error), "out of memory");
        return -ENOMEM;
    }
    int rc = parse_args(h, b, args, 0);
    if (rc == 0)
        rc = can_sim_nodes_init(&b->nodes, w, h->error, sizeof(h->error));
    if (rc != 0) {
        free(b);
        free(bus);
        return rc;
    }
    snprintf(b->iface, sizeof(b->iface), "vbus");
    can_vbus_init(bus);
    can_vbus_attach(bus, 0, &b->tr);
    can_vbus_attach(bus, 1, &b->peer);
    bus->pump = nodes_pump;
    bus->pump_user = b;
    b->vbus = bus;
    return open_common(h, b, w);
}

/* Reads what is waiting from earlier ticks without waiting: late heartbeats,
 * duplicates, stale sensor frames (accepted for their counters, not used). */
static void drain(hal_bus_t *b, int act)
{
    hyq_can_frame_t f;
    uint64_t ts;
    hyq_sensors_t scratch;
    int r;
    while ((r = bus_recv(b, &f, &ts)) > 0) {
        if (r != 1 || !act)
            continue;
        const int idx = hyq_can_accept(&b->ep, &f);
        if (idx >= 0 && !hyq_can_read_sensor(idx, &f, &scratch))
            on_heartbeat(b, idx, &f);
    }
}

/* The sensor-frame bit of a frame's id (0: not a sensor frame), whatever its payload. */
static uint32_t sensor_slot(const hyq_can_frame_t *f)
{
    hyq_sensors_t scratch;
    const int idx = hyq_can_msg_index(f->id);
    return idx >= 0 ? hyq_can_read_sensor(idx, f, &scratch) : 0u;
}

/* A tick of a bus-off controller: nothing goes out, nothing comes in. */
static int bus_off_tick(hal_bus_t *b, hyq_sensors_t *out, uint64_t *now_us)
{
    if (!b->bus_off) {
        b->bus_off = 1;
        b->tr.health.bus_off_count++;
        bus_fault(b, HYQ_FAULT_BUS_OFF);
    }
    b->tr.health.state = CAN_BUS_OFF;
    b->ff.counts.busoff_ticks++;
    drain(b, 0);
    *out = b->last;
    out->fresh = 0u;
    *now_us = b->tick * b->tick_us;
    return 0;
}

static int bus_read_sensors(hal_t *h, hyq_sensors_t *out, uint64_t *now_us)
{
    hal_bus_t *b = h->priv;
    hyq_can_frame_t f;
    if (b->vbus)
        b->vbus->now_us = b->tick * b->tick_us;
    if (faulting(b) && can_ff_bus_off(&b->ff, b->tick))
        return bus_off_tick(b, out, now_us);
    if (b->bus_off) { /* recovered (restart-ms) */
        b->bus_off = 0;
        b->tr.health.state = CAN_BUS_ERROR_ACTIVE;
    }
    drain(b, 1);
    if (faulting(b)) { /* replay: recorded frames reach both ends ahead of this tick's genuine ones */
        hyq_can_frame_t rp[2 * HYQ_CAN_NUM_MESSAGES];
        const int n = can_ff_replay(&b->ff, b->tick, 1, rp, (int)(sizeof(rp) / sizeof(rp[0])));
        for (int i = 0; i < n; i++)
            bus_send_raw(b, &rp[i]);
        b->replay_n = can_ff_replay(&b->ff, b->tick, 0, b->replay_rx,
                                    (int)(sizeof(b->replay_rx) / sizeof(b->replay_rx[0])));
        b->replay_next = 0;
    }
    hyq_can_make_sync(&b->ep, b->tick, &f);
    const uint64_t t_sync = wall_us();
    int rc = bus_send(b, &f);
    if (rc == 0 && b->tick % HYQ_CAN_HEARTBEAT_TICKS == 0) { /* with the next of our receive counters */
        const unsigned kind = b->ctrl_heartbeats++ % HYQ_CAN_NUM_STAT_KINDS;
        hyq_can_make_heartbeat(&b->ep, HYQ_CAN_NODE_CTRL, HYQ_NODE_ARMED, b->ep.flood ? HYQ_FAULT_FRAME_FLOOD : HYQ_FAULT_NONE,
                               kind, hyq_can_stat(&b->ep.stats, kind), &f);
        rc = bus_send(b, &f);
    }
    if (rc != 0) {
        snprintf(h->error, sizeof(h->error), "send SYNC: %s", strerror(-rc));
        return rc;
    }
    /* mask: sensor frames accepted; seen: sensor frames that arrived rejected
     * and may have been this tick's (or were dropped on arrival) -- most
     * likely nothing more will come for those.  A valid frame of another tick
     * (stale, replayed) does not end the wait for the genuine one. */
    uint32_t mask = 0, seen = 0;
    int any = 0;
    uint64_t last_ts = 0;
    int wait_ms = b->timeout_ms;
    if (b->silent_ticks) {
        wait_ms = (b->timeout_ms + (int)BUS_LOST_TICKS - 1) / (int)BUS_LOST_TICKS;
        if (wait_ms > BUS_LOST_WAIT_MS)
            wait_ms = BUS_LOST_WAIT_MS;
    }
    const uint64_t end = mono_ms() + (uint64_t)wait_ms;
    /* Once every slot has its frame or a rejected one that may be this tick's,
     * only a short grace (timeout / BUS_LOST_TICKS, at most BUS_LOST_WAIT_MS)
     * is left for a genuine frame that may still come after a forged or
     * replayed one. */
    uint64_t grace_ms = (uint64_t)(b->timeout_ms + (int)BUS_LOST_TICKS - 1) / BUS_LOST_TICKS;
    if (grace_ms > BUS_LOST_WAIT_MS)
        grace_ms = BUS_LOST_WAIT_MS;
    uint64_t grace_end = 0;
    while (mask != HYQ_CAN_SENSOR_ALL) {
        uint64_t ts = 0;
        int r = bus_recv(b, &f, &ts);
        if (r < 0) {
            snprintf(h->error, sizeof(h->error), "receive: %s", strerror(-r));
            return r;
        }
        if (r == 0) {
            const uint64_t now = mono_ms();
            if ((mask | seen) == HYQ_CAN_SENSOR_ALL && !grace_end)
                grace_end = now + grace_ms < end ? now + grace_ms : end;
            const uint64_t until = grace_end ? grace_end : end;
            int w = now < until ? can_wait(&b->tr, (int)(until - now)) : 0;
            if (w < 0)
                return w;
            if (w == 0 && (b->vbus || mono_ms() >= until)) {
                b->timeouts += (mask | seen) != HYQ_CAN_SENSOR_ALL;
                break; /* the deadline: go on with what arrived */
            }
            continue;
        }
        any = 1;
        if (r == 2) {
            seen |= sensor_slot(&f);
            continue;
        }
        const int idx = hyq_can_accept(&b->ep, &f);
        if (idx < 0) {
            /* a valid frame of another tick (stale) is not this tick's; anything
             * else rejected may be this tick's frame, corrupted */
            if (idx != HYQ_CAN_REJ_STALE)
                seen |= sensor_slot(&f);
            continue;
        }
        const uint32_t bit = hyq_can_read_sensor(idx, &f, &b->last);
        if (bit) {
            mask |= bit;
            last_ts = ts;
        } else {
            on_heartbeat(b, idx, &f);
        }
    }
    if (b->ep.stats.counter_errors > 0)
        bus_fault(b, HYQ_FAULT_FRAME_ERRORS); /* a message's wrong-counter bucket overflowed */
    if (b->ep.flood)
        bus_fault(b, HYQ_FAULT_FRAME_FLOOD);  /* rejected frames outnumbered a message's genuine ones */
    if (!any) {
        b->ticks_silent++;
        if (++b->silent_ticks >= BUS_LOST_TICKS) {
            bus_fault(b, HYQ_FAULT_SIM_LOST);
            snprintf(h->error, sizeof(h->error),
                     "simulator lost: tick %u, no frame for %u ticks (the last within %d ms) [fault %d SIM_LOST]",
                     b->tick, b->silent_ticks, wait_ms, HYQ_FAULT_SIM_LOST);
            fprintf(stderr, "hal %s: %s\n", b->iface, h->error);
            return -ETIMEDOUT;
        }
    } else {
        b->silent_ticks = 0;
    }
    if (mask != HYQ_CAN_SENSOR_ALL)
        b->ticks_degraded++;
    if (!b->vbus && mask == HYQ_CAN_SENSOR_ALL && last_ts >= t_sync) {
        const uint64_t rtt = last_ts - t_sync;
        b->rtt_n++;
        b->rtt_sum_us += rtt;
        if (rtt > b->rtt_max_us)
            b->rtt_max_us = rtt;
    }
    *out = b->last;
    out->fresh = hyq_can_sensor_fresh(mask);
    *now_us = b->tick * b->tick_us;
    return 0;
}

static int bus_write_command(hal_t *h, const hyq_command_t *cmd)
{
    hal_bus_t *b = h->priv;
    hyq_can_frame_t f[HYQ_NUM_LEGS];
    hyq_can_make_command(&b->ep, cmd, f);
    for (int i = 0; i < HYQ_NUM_LEGS; i++) {
        int rc = bus_send(b, &f[i]);
        if (rc != 0) {
            snprintf(h->error, sizeof(h->error), "send VALVE_CMD: %s", strerror(-rc));
            return rc;
        }
    }
    b->tick++;
    return 0;
}

static void write_stats(const hal_bus_t *b)
{
    hyq_can_rx_stats_t nodes; /* the nodes' own counts, from their heartbeats */
    memset(&nodes, 0, sizeof(nodes));
#define NODE_STAT(value, NAME, field) nodes.field = nodes_stat(b, value);
    HYQ_CAN_STAT_KINDS(NODE_STAT)
#undef NODE_STAT
    char line[3200];
    json_out_t j;
    json_init_line(&j, line, sizeof(line));
    json_begin_object(&j, NULL);
    json_string(&j, "iface", b->iface);
    json_int(&j, "ticks", b->tick);
    can_stats_json(&j, &b->ep.stats, &b->tr.health);
    json_int(&j, "timeouts", (long long)b->timeouts);
    json_int(&j, "ticks_degraded", (long long)b->ticks_degraded);
    json_int(&j, "ticks_silent", (long long)b->ticks_silent);
    json_int(&j, "bus_off_count", (long long)b->tr.health.bus_off_count);
    json_bool(&j, "frame_flood", b->ep.flood);
    json_int(&j, "heartbeats", b->heartbeats);
    json_begin_object(&j, "nodes");
    can_stats_rx_json(&j, &nodes);
    json_end_object(&j);
    if (b->vbus) { /* in process we also know the nodes' counts without the bus */
        json_begin_object(&j, "nodes_local");
        can_stats_rx_json(&j, &b->nodes.ep.stats);
        json_end_object(&j);
    }
    json_number(&j, "rtt_mean_us", b->rtt_n ? (double)b->rtt_sum_us / (double)b->rtt_n : 0.0);
    json_int(&j, "rtt_max_us", (long long)b->rtt_max_us);
    json_begin_object(&j, "injected");
    json_int(&j, "corrupted", (long long)b->ff.counts.corrupted);
    json_int(&j, "dropped", (long long)b->ff.counts.dropped);
    json_int(&j, "duplicated", (long long)b->ff.counts.duplicated);
    json_int(&j, "busoff_ticks", (long long)b->ff.counts.busoff_ticks);
    json_int(&j, "busoff_frames", (long long)b->ff.counts.busoff_frames);
    json_int(&j, "replayed", (long long)b->ff.counts.replayed);
    json_end_object(&j);
    json_end_object(&j);
    if (b->stats_path[0]) {
        FILE *fp = fopen(b->stats_path, "w");
        if (fp) {
            fprintf(fp, "%s\n", line);
            fclose(fp);
        } else {
            fprintf(stderr, "hal %s: cannot write %s\n", b->iface, b->stats_path);
        }
    }
    if (hyq_can_rejected(&b->ep.stats) || b->timeouts)
        fprintf(stderr, "hal %s: %s\n", b->iface, line);
}

/* After SHUTDOWN every node answers with all its receive counters: read them
 * (over can:IFACE waiting up to timeout=MS), so the counts end exact. */
static void read_final_report(hal_bus_t *b)
{
    const uint32_t want = b->heartbeats + (HYQ_CAN_NUM_NODES - 1u) * HYQ_CAN_NUM_STAT_KINDS;
    const uint64_t end = mono_ms() + (uint64_t)b->timeout_ms;
    if (b->vbus)
        nodes_pump(b);
    while (b->heartbeats < want) {
        drain(b, 1);
        if (b->vbus || b->heartbeats >= want || mono_ms() >= end || b->silent_ticks >= BUS_LOST_TICKS)
            break;
        can_wait(&b->tr, (int)(end - mono_ms()));
    }
}

/* The end of the trial: SHUTDOWN (the nodes stop; ./hyq_sim exits), the
 * nodes' final report, the statistics. */
static void bus_finish(hal_t *h)
{
    hal_bus_t *b = h->priv;
    if (!b || b->finished || !b->tr.ops)
        return;
    b->finished = 1;
    b->faults_on = 0; /* SHUTDOWN must get through */
    b->have_dup_rx = 0;
    hyq_can_frame_t f;
    hyq_can_make_arm(&b->ep, HYQ_ARM_SHUTDOWN, b->tick, &f);
    if (bus_send(b, &f) == 0)
        read_final_report(b);
    write_stats(b);
}

static void bus_close(hal_t *h)
{
    hal_bus_t *b = h->priv;
    if (!b)
        return;
    bus_finish(h);
    if (b->tr.ops)
        can_close(&b->tr);
    if (b->log)
        fclose(b->log);
    if (b->vbus) {
        can_close(&b->peer);
        can_sim_nodes_free(&b->nodes);
        free(b->vbus);
    }
    can_auth_close(b->auth);
    can_auth_close(b->nodes_auth);
    free(b);
    h->priv = NULL;
}

static int bus_inject(hal_t *h, const hal_fault_spec_t *f)
{
    hal_bus_t *b = h->priv;
    if (f->kind == HAL_FAULT_KILL_SIM && !b->vbus) {
        snprintf(h->error, sizeof(h->error),
                 "over can:IFACE the simulator is another process: give it to ./hyq_sim (--fault=kill-sim:AT)");
        return -ENOTSUP;
    }
    return can_ff_add(&b->ff, f, (double)b->tick_us * 1e-6);
}

static int bus_health(hal_t *h, hal_health_t *out)
{
    const hal_bus_t *b = h->priv;
    *out = b->faults;
    out->valve_timeouts = -1;
    if (b->vbus) { /* the simulator is in this process */
        hyq_sim_state_t st;
        hyq_sim_read(b->nodes.sim, &st);
        out->valve_timeouts = st.valve_timeouts;
    }
    /* the nodes' counts as they reported them over the bus (vbus too: the same path) */
    out->frames_rejected = hyq_can_rejected(&b->ep.stats) + nodes_rejected(b);
    out->frames_lost = b->ep.stats.lost + nodes_stat(b, HYQ_CAN_STAT_KIND_LOST);
    out->n_rx = (int)HYQ_CAN_NUM_STAT_KINDS;
    for (unsigned k = 0; k < HYQ_CAN_NUM_STAT_KINDS && k < HAL_HEALTH_MAX_RX; k++) {
        out->rx[k].name = hyq_can_stat_name(k);
        out->rx[k].ctrl = hyq_can_stat(&b->ep.stats, k);
        out->rx[k].nodes = nodes_stat(b, k);
    }
    out->ticks_degraded = b->ticks_degraded;
    out->ticks_silent = b->ticks_silent;
    out->frames_corrupted = b->ff.counts.corrupted;
    out->frames_dropped = b->ff.counts.dropped;
    out->frames_duplicated = b->ff.counts.duplicated;
    out->busoff_ticks = b->ff.counts.busoff_ticks;
    out->frames_replayed = b->ff.counts.replayed;
    return 0;
}

const hal_ops_t hal_can_ops = {
    .name = "can",
    .help = "IFACE[,timeout=MS,connect=MS,spin=US,stats=PATH]: the robot (or ./hyq_sim) over SocketCAN, lock-step",
    .open = can_open,
    .read_sensors = bus_read_sensors,
    .write_command = bus_write_command,
    .ground_truth = NULL,
    .inject = bus_inject,
    .finish = bus_finish,
    .close = bus_close,
    .health = bus_health,
};

const hal_ops_t hal_vbus_ops = {
    .name = "vbus",
    .help = "[stats=PATH,log=PATH]: the ODE HyQ in this process behind the CAN frames (codec + E2E), deterministic",
    .open = vbus_open,
    .read_sensors = bus_read_sensors,
    .write_command = bus_write_command,
    .ground_truth = NULL,
    .inject = bus_inject,
    .finish = bus_finish,
    .close = bus_close,
    .health = bus_health,
};
