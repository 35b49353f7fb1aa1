/*
 * hal_can.c - HAL backends that reach the robot through the CAN protocol of
 * hal/can/hyq.dbc:
 *
 *   can:IFACE[,timeout=MS][,connect=MS][,spin=US][,stats=PATH]
 *        SocketCAN (e.g. can:vcan0) with ./hyq_sim --bus=can:IFACE, or the
 *        robot, on the other end.
 *   vbus[:stats=PATH][,log=PATH]
 *        the same frames over an in-process virtual bus to the ODE HyQ
 *        (hal/can/can_sim_nodes.c): every ordinary trial exercises the codec
 *        and the E2E checks, deterministically, and gives bit for bit the
 *        trial a two-process run over vcan gives.
 *
 * One tick: read_sensors sends SYNC(k) and waits (lock-step, with a timeout)
 * for the 12 sensor frames; write_command sends the 4 valve frames.  The clock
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

#include "can/can_sim_nodes.h"
#include "can/can_transport.h"
#include "can/can_vbus.h"
#include "can/hyq_can_map.h"
#include "fault_codes.h"

#define DEFAULT_TIMEOUT_MS 1000
#define DEFAULT_CONNECT_MS 15000
#define ARM_RETRY_MS 250
#define DEFAULT_SPIN_US 0 /* measured in the TCG VM: sleeping beats spinning there */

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
    /* what the nodes report */
    uint8_t node_state[HYQ_CAN_NUM_NODES], node_fault[HYQ_CAN_NUM_NODES], node_rejected[HYQ_CAN_NUM_NODES];
    uint32_t heartbeats;
    /* lock-step round trip SYNC sent -> last sensor frame received (kernel time stamps) */
    uint64_t rtt_n, rtt_sum_us, rtt_max_us;
    uint64_t timeouts;
} hal_bus_t;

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

/* One candump -L line: "(sec.usec) vbus ID#DATA", virtual time. */
static void log_frame(hal_bus_t *b, const hyq_can_frame_t *f)
{
    if (!b->log)
        return;
    const uint64_t t = b->vbus->now_us;
    fprintf(b->log, "(%llu.%06llu) vbus %03X#", (unsigned long long)(t / 1000000u), (unsigned long long)(t % 1000000u),
            (unsigned)(f->id & HYQ_CAN_SFF_MASK));
    for (unsigned i = 0; i < f->len; i++)
        fprintf(b->log, "%02X", f->data[i]);
    fputc('\n', b->log);
}

/* Sends, retrying while the transmit queue is full (bounded by the timeout). */
static int bus_send(hal_bus_t *b, const hyq_can_frame_t *f)
{
    const uint64_t end = mono_ms() + (uint64_t)b->timeout_ms;
    for (;;) {
        int rc = can_send(&b->tr, f);
        if (rc == 0 && b->vbus)
            log_frame(b, f);
        if (rc != -EAGAIN)
            return rc;
        if (b->vbus || mono_ms() > end)
            return -ETIMEDOUT;
        struct timespec nap = { 0, 100000 };
        nanosleep(&nap, NULL);
    }
}

/* The vbus pump: the simulated nodes handle what the controller sent. */
static void nodes_pump(void *user)
{
    hal_bus_t *b = user;
    hyq_can_frame_t f, out[CAN_SIM_MAX_REPLY];
    uint64_t ts;
    while (can_recv(&b->peer, &f, &ts) == 1) {
        const int n = can_sim_nodes_on_frame(&b->nodes, &f, out);
        for (int i = 0; i < n; i++)
            if (can_send(&b->peer, &out[i]) == 0)
                log_frame(b, &out[i]);
    }
}

static void on_heartbeat(hal_bus_t *b, int idx, const hyq_can_frame_t *f)
{
    uint8_t st, fault, rej;
    const int node = hyq_can_read_heartbeat(idx, f, &st, &fault, &rej);
    if (node > 0 && node < (int)HYQ_CAN_NUM_NODES) {
        b->node_state[node] = st;
        b->node_fault[node] = fault;
        b->node_rejected[node] = rej;
        b->heartbeats++;
    }
}

/* ARM, then wait until every node reports ARMED (re-sending ARM meanwhile). */
static int bus_connect(hal_t *h, hal_bus_t *b)
{
    const uint64_t end = mono_ms() + (uint64_t)b->connect_ms;
    uint64_t next_arm = 0;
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
            hyq_can_make_arm(&b->ep, HYQ_ARM_ARM, &f);
            int rc = bus_send(b, &f);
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
        const int idx = hyq_can_accept(&b->ep, &f);
        if (idx >= 0)
            on_heartbeat(b, idx, &f);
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
        } else {
            snprintf(h->error, sizeof(h->error), "unknown argument '%s' (known: timeout, connect, spin, stats; vbus: log)", tok);
            return -EINVAL;
        }
    }
    if (need_iface && !b->iface[0]) {
        snprintf(h->error, sizeof(h->error), "expected an interface: --hal=can:IFACE, e.g. can:vcan0");
        return -EINVAL;
    }
    return 0;
}

static int open_common(hal_t *h, hal_bus_t *b, const hal_world_options_t *w)
{
    hyq_can_endpoint_init(&b->ep, HYQ_CAN_MASK_CTRL);
    b->tick_us = (uint64_t)(w->physics_dt * w->substeps * 1e6 + 0.5);
    h->priv = b;
    int rc = bus_connect(h, b);
    if (rc != 0) {
        h->ops->close(h);
        h->priv = NULL;
    }
    return rc;
}

static int can_open(hal_t *h, const char *args, const hal_world_options_t *w)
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

static int vbus_open(hal_t *h, const char *args, const hal_world_options_t *w)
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

static int bus_read_sensors(hal_t *h, hyq_sensors_t *out, uint64_t *now_us)
{
    hal_bus_t *b = h->priv;
    hyq_can_frame_t f;
    if (b->vbus)
        b->vbus->now_us = b->tick * b->tick_us;
    hyq_can_make_sync(&b->ep, b->tick, &f);
    const uint64_t t_sync = wall_us();
    int rc = bus_send(b, &f);
    if (rc == 0 && b->tick % HYQ_CAN_HEARTBEAT_TICKS == 0) {
        const uint8_t state = HYQ_NODE_ARMED;
        hyq_can_make_heartbeat(&b->ep, HYQ_CAN_NODE_CTRL, state, HYQ_FAULT_NONE, hyq_can_rejected(&b->ep.stats), &f);
        rc = bus_send(b, &f);
    }
    if (rc != 0) {
        snprintf(h->error, sizeof(h->error), "send SYNC: %s", strerror(-rc));
        return rc;
    }
    uint32_t mask = 0;
    uint64_t last_ts = 0;
    const uint64_t end = mono_ms() + (uint64_t)b->timeout_ms;
    while (mask != HYQ_CAN_SENSOR_ALL) {
        uint64_t ts = 0;
        int r = can_recv(&b->tr, &f, &ts);
        if (r < 0) {
            snprintf(h->error, sizeof(h->error), "receive: %s", strerror(-r));
            return r;
        }
        if (r == 0) {
            const uint64_t now = mono_ms();
            int w = now < end ? can_wait(&b->tr, (int)(end - now)) : 0;
            if (w < 0)
                return w;
            if (w == 0 && (b->vbus || mono_ms() >= end)) {
                b->timeouts++;
                snprintf(h->error, sizeof(h->error),
                         "simulator lost: tick %u, sensor frames 0x%03x of 0x%03x within %d ms [fault %d SIM_LOST]",
                         b->tick, mask, HYQ_CAN_SENSOR_ALL, b->timeout_ms, HYQ_FAULT_SIM_LOST);
                fprintf(stderr, "hal %s: %s\n", b->iface, h->error);
                return -ETIMEDOUT;
            }
            continue;
        }
        const int idx = hyq_can_accept(&b->ep, &f);
        if (idx < 0)
            continue;
        const uint32_t bit = hyq_can_read_sensor(idx, &f, out);
        if (bit) {
            mask |= bit;
            last_ts = ts;
        } else {
            on_heartbeat(b, idx, &f);
        }
    }
    if (!b->vbus && last_ts >= t_sync) {
        const uint64_t rtt = last_ts - t_sync;
        b->rtt_n++;
        b->rtt_sum_us += rtt;
        if (rtt > b->rtt_max_us)
            b->rtt_max_us = rtt;
    }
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
    const hyq_can_rx_stats_t *s = &b->ep.stats;
    const can_health_t *hl = &b->tr.health;
    unsigned nodes_rej = 0; /* the nodes' own count, from their last heartbeats */
    for (unsigned n = 1; n < HYQ_CAN_NUM_NODES; n++)
        nodes_rej = b->node_rejected[n] > nodes_rej ? b->node_rejected[n] : nodes_rej;
    char line[1024];
    snprintf(line, sizeof(line),
             "{\"iface\": \"%s\", \"ticks\": %u, \"tx_frames\": %llu, \"rx_frames\": %llu, \"tx_full\": %llu, "
             "\"rx_overflow\": %llu, \"error_frames\": %llu, \"bus_state\": \"%s\", \"accepted\": %u, "
             "\"rejected\": %u, \"unknown_id\": %u, \"bad_length\": %u, \"bad_crc\": %u, \"repeated\": %u, "
             "\"wrong_sequence\": %u, \"lost\": %u, \"timeouts\": %llu, \"nodes_rejected_max\": %u, "
             "\"heartbeats\": %u, \"rtt_mean_us\": %.1f, \"rtt_max_us\": %llu}",
             b->iface, b->tick, (unsigned long long)hl->tx_frames, (unsigned long long)hl->rx_frames,
             (unsigned long long)hl->tx_full, (unsigned long long)hl->rx_overflow,
             (unsigned long long)hl->rx_error_frames, can_bus_state_name(hl->state), s->accepted,
             hyq_can_rejected(s), s->unknown_id, s->bad_length, s->bad_crc, s->repeated, s->wrong_sequence, s->lost,
             (unsigned long long)b->timeouts, nodes_rej, b->heartbeats,
             b->rtt_n ? (double)b->rtt_sum_us / (double)b->rtt_n : 0.0, (unsigned long long)b->rtt_max_us);
    if (b->stats_path[0]) {
        FILE *fp = fopen(b->stats_path, "w");
        if (fp) {
            fprintf(fp, "%s\n", line);
            fclose(fp);
        } else {
            fprintf(stderr, "hal %s: cannot write %s\n", b->iface, b->stats_path);
        }
    }
    if (hyq_can_rejected(s) || b->timeouts)
        fprintf(stderr, "hal %s: %s\n", b->iface, line);
}

static void bus_close(hal_t *h)
{
    hal_bus_t *b = h->priv;
    if (!b)
        return;
    if (b->tr.ops) {
        hyq_can_frame_t f;
        hyq_can_make_arm(&b->ep, HYQ_ARM_SHUTDOWN, &f); /* the nodes stop; ./hyq_sim exits */
        bus_send(b, &f);
        if (b->vbus)
            nodes_pump(b);
        write_stats(b);
        can_close(&b->tr);
    }
    if (b->log)
        fclose(b->log);
    if (b->vbus) {
        can_close(&b->peer);
        can_sim_nodes_free(&b->nodes);
        free(b->vbus);
    }
    free(b);
    h->priv = NULL;
}

const hal_ops_t hal_can_ops = {
    .name = "can",
    .help = "IFACE[,timeout=MS,connect=MS,spin=US,stats=PATH]: the robot (or ./hyq_sim) over SocketCAN, lock-step",
    .open = can_open,
    .read_sensors = bus_read_sensors,
    .write_command = bus_write_command,
    .ground_truth = NULL,
    .close = bus_close,
};

const hal_ops_t hal_vbus_ops = {
    .name = "vbus",
    .help = "[stats=PATH,log=PATH]: the ODE HyQ in this process behind the CAN frames (codec + E2E), deterministic",
    .open = vbus_open,
    .read_sensors = bus_read_sensors,
    .write_command = bus_write_command,
    .ground_truth = NULL,
    .close = bus_close,
};
