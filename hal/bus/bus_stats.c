/*
 * bus_stats.c - what the controller's end of the bus learns and counts: the
 * nodes' heartbeats (their state, fault and receive counters), the bus faults
 * seen or reported, the CAN controllers' states, the health the trial reports
 * (summary.json "hal_health") and the statistics handed to the program when
 * the backend finishes (hal_bus.h).
 *
 * A heartbeat is one frame anyone who knows the CRC (or a node with the key)
 * can forge, so what it says is taken as a report, bounded: a receive counter
 * only grows, and by no more than the bus can carry since that node's last
 * report of it; a fault or a bus state is recorded as the node's report
 * ("reported_by"), never as this end's own.
 */
#include "bus.h"

#include <string.h>

#include "fault_codes.h"
#include "hyq_sim.h"

static const char *const NODE_NAMES[HYQ_CAN_NUM_NODES] = { "CTRL", "LEG_LF", "LEG_RF", "LEG_LH", "LEG_RH", "FOOT",
                                                           "IMU" };
_Static_assert(HYQ_CAN_NODE_IMU == 6 && HYQ_CAN_NODE_LEG_LF == 1 && HYQ_CAN_NODE_FOOT == 5,
               "NODE_NAMES follows the DBC's node list");

const char *bus_node_name(unsigned node)
{
    return node < HYQ_CAN_NUM_NODES ? NODE_NAMES[node] : NULL;
}

/* Records a fault the first time it is seen (by us: node 0) or reported (by a node). */
static void record_fault(hal_bus_t *b, uint8_t code, unsigned node)
{
    hal_health_t *hl = &b->faults;
    const char *by = node ? NODE_NAMES[node] : NULL;
    for (int i = 0; i < hl->n_faults; i++)
        if (hl->faults[i].code == code && !hl->faults[i].reported_by == !by)
            return;
    if (hl->n_faults < HAL_HEALTH_MAX_FAULTS) {
        hl->faults[hl->n_faults].code = code;
        hl->faults[hl->n_faults].tick = b->tick;
        hl->faults[hl->n_faults].reported_by = by;
        hl->n_faults++;
    }
}

void bus_fault(hal_bus_t *b, uint8_t code)
{
    record_fault(b, code, 0u);
}

void bus_state_change(hal_bus_t *b, unsigned node, can_bus_state_t state, int plausible)
{
    hal_health_t *hl = &b->faults;
    if (hl->n_bus_states >= HAL_HEALTH_MAX_BUS_STATES)
        return;
    hl->bus_states[hl->n_bus_states].tick = b->tick;
    hl->bus_states[hl->n_bus_states].state = can_bus_state_name(state);
    hl->bus_states[hl->n_bus_states].source = node ? NODE_NAMES[node] : "controller";
    hl->bus_states[hl->n_bus_states].plausible = plausible;
    hl->n_bus_states++;
}

void bus_watch_transport(hal_bus_t *b)
{
    const can_health_t *t = &b->tr.health;
    if (t->rx_error_frames > b->error_frames) { /* bus-state reports: a healthy bus has none */
        hyq_can_flood_add(&b->ep, (unsigned)(t->rx_error_frames - b->error_frames));
        b->error_frames = t->rx_error_frames;
    }
    if (t->state != b->own_state) { /* BUS_OFF itself is recorded at the tick's end unless contradicted */
        b->own_state = t->state;
        bus_state_change(b, 0u, t->state, 1);
    }
}

void bus_contradict_bus_off(hal_bus_t *b)
{
    if (b->own_state != CAN_BUS_OFF || b->bus_off) /* (an injected bus-off tick hears nothing) */
        return;
    hal_health_t *hl = &b->faults;
    for (int i = hl->n_bus_states; i-- > 0;)
        if (!strcmp(hl->bus_states[i].source, "controller")) {
            hl->bus_states[i].plausible = 0; /* a bus-off controller neither sends nor receives */
            break;
        }
    b->tr.health.state = b->own_state = CAN_BUS_ERROR_ACTIVE;
    hyq_can_flood_add(&b->ep, HYQ_CAN_FLOOD_LIMIT); /* a spoofed bus state: the detector trips */
}

/* A heartbeat's receive counter against the node's last report of it: the
 * growth, or -1 when it shrank or grew more than the bus can carry since. */
static int64_t counter_growth(const hal_bus_t *b, int node, unsigned kind, uint32_t count)
{
    const int seen = (b->node_stat_seen[node] >> kind) & 1u;
    const uint32_t prev = seen ? b->node_stat_wire[node][kind] : 0u;
    const uint64_t since = (uint64_t)(b->tick - (seen ? b->node_stat_tick[node][kind] : 0u)) + 1u;
    const uint64_t growth = (uint32_t)((count - prev) % HYQ_CAN_STAT_COUNT_MOD);
    return growth <= since * HYQ_CAN_MAX_FRAMES_PER_TICK ? (int64_t)growth : -1;
}

void bus_on_heartbeat(hal_bus_t *b, int idx, const hyq_can_frame_t *f)
{
    uint8_t st, fault, kind;
    uint32_t count;
    const int node = hyq_can_read_heartbeat(idx, f, &st, &fault, &kind, &count);
    if (node <= 0 || node >= (int)HYQ_CAN_NUM_NODES)
        return;
    b->node_state[node] = st;
    b->node_fault[node] = fault;
    b->heartbeats++;
    if (kind < HYQ_CAN_NUM_STAT_KINDS) { /* counters only grow, the difference mod 2^28, within the bus's rate */
        const int64_t growth = counter_growth(b, node, kind, count);
        if (growth < 0) {
            hyq_can_count_implausible(&b->ep); /* kept: the last plausible report */
        } else {
            b->node_stats[node][kind] += (uint64_t)growth;
            b->node_stat_wire[node][kind] = count;
            b->node_stat_tick[node][kind] = b->tick;
            b->node_stat_seen[node] |= 1u << kind;
        }
    }
    if (fault == HYQ_FAULT_BUS_OFF && !b->node_bus_off[node]) {
        b->node_bus_off[node] = 1;
        bus_state_change(b, (unsigned)node, CAN_BUS_OFF, 1);
    }
    if (fault != HYQ_FAULT_NONE)
        record_fault(b, fault, (unsigned)node); /* e.g. the valve watchdog's CMD_TIMEOUT, the nodes' FRAME_FLOOD */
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

/* The nodes' receive counters as they reported them. */
static void nodes_rx_stats(const hal_bus_t *b, hyq_can_rx_stats_t *s)
{
    memset(s, 0, sizeof(*s));
#define NODE_STAT(value, NAME, field) s->field = nodes_stat(b, value);
    HYQ_CAN_STAT_KINDS(NODE_STAT)
#undef NODE_STAT
}

int bus_health(hal_t *h, hal_health_t *out)
{
    const hal_bus_t *b = h->priv;
    *out = b->faults;
    out->valve_timeouts = -1;
    out->bus_authenticated = b->ep.auth != NULL;
    if (b->vbus) { /* the simulator is in this process */
        hyq_sim_state_t st;
        hyq_sim_read(b->nodes.sim, &st);
        out->valve_timeouts = st.valve_timeouts;
    }
    /* the nodes' counts as they reported them over the bus (vbus too: the same path) */
    hyq_can_rx_stats_t nodes;
    nodes_rx_stats(b, &nodes);
    out->frames_rejected = hyq_can_rejected(&b->ep.stats) + hyq_can_rejected(&nodes);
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

void bus_stats(const hal_bus_t *b, hal_bus_stats_t *out)
{
    memset(out, 0, sizeof(*out));
    out->iface = b->cfg.iface;
    out->ticks = b->tick;
    out->rx = b->ep.stats;
    out->transport = b->tr.health;
    out->timeouts = b->timeouts;
    out->ticks_degraded = b->ticks_degraded;
    out->ticks_silent = b->ticks_silent;
    out->ticks_caught_up = b->ticks_caught_up;
    out->frame_flood = b->ep.flood;
    out->heartbeats = b->heartbeats;
    nodes_rx_stats(b, &out->nodes);
    out->nodes_local = b->vbus ? &b->nodes.ep.stats : NULL;
    out->rtt_mean_us = b->rtt_n ? (double)b->rtt_sum_us / (double)b->rtt_n : 0.0;
    out->rtt_max_us = b->rtt_max_us;
    out->injected = b->ff.counts;
}
