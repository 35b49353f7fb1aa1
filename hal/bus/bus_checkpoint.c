/*
 * bus_checkpoint.c - the vbus backend's complete state between two ticks as
 * checkpoint sections (hal.h: checkpoint_save / checkpoint_restore;
 * docs/checkpoints.md): the simulator behind the nodes, then one section of
 * both ends' protocol state (E2E counters and windows, the nodes' clock,
 * states and counters, the controller end's degraded-operation state and
 * statistics) and the frames on the virtual bus.  Not carried, so refused:
 * --bus-auth (the MAC contexts) and injected faults (their streams).
 */
#include "bus.h"

#include <errno.h>
#include <string.h>

#include "hal_checkpoint.h"

static void e2e_rx_io(ckpt_io_t *io, hyq_e2e_rx_t *r)
{
    ckpt_io_u32(io, &r->last_tick, 1);
    ckpt_io_u8(io, &r->last_counter, 1);
    ckpt_io_u8(io, &r->synced, 1);
    ckpt_io_u8(io, &r->candidate, 1);
    ckpt_io_u8(io, &r->has_candidate, 1);
    ckpt_io_u8(io, &r->wrong_counters, 1);
    ckpt_io_u8(io, &r->flood, 1);
}

static void endpoint_io(ckpt_io_t *io, hyq_can_endpoint_t *ep)
{
    _Static_assert(sizeof(ep->stats) % sizeof(uint64_t) == 0, "hyq_can_rx_stats_t is made of uint64_t");
    ckpt_io_u32(io, &ep->node_mask, 1);
    ckpt_io_u32(io, &ep->tick, 1);
    ckpt_io_u8(io, &ep->clock_set, 1);
    ckpt_io_u8(io, &ep->flood, 1);
    ckpt_io_u8(io, ep->tx_counter, HYQ_CAN_NUM_MESSAGES);
    for (unsigned i = 0; i < HYQ_CAN_NUM_MESSAGES; i++)
        e2e_rx_io(io, &ep->rx[i]);
    ckpt_io_u64(io, (uint64_t *)(void *)&ep->stats, sizeof(ep->stats) / sizeof(uint64_t));
}

static void frame_io(ckpt_io_t *io, hyq_can_frame_t *f)
{
    ckpt_io_u32(io, &f->id, 1);
    ckpt_io_u8(io, &f->len, 1);
    ckpt_io_u8(io, &f->flags, 1);
    ckpt_io_u8(io, f->data, sizeof(f->data));
}

static void health_io(ckpt_io_t *io, can_health_t *h)
{
    ckpt_io_u64(io, &h->tx_frames, 1);
    ckpt_io_u64(io, &h->tx_full, 1);
    ckpt_io_u64(io, &h->tx_errors, 1);
    ckpt_io_u64(io, &h->rx_frames, 1);
    ckpt_io_u64(io, &h->rx_overflow, 1);
    ckpt_io_u64(io, &h->rx_error_frames, 1);
    ckpt_io_u64(io, &h->bus_off_count, 1);
    int state = (int)h->state;
    ckpt_io_int(io, &state, 1);
    if (io->mode == CKPT_IO_READ)
        h->state = (can_bus_state_t)state;
}

static void sensors_io(ckpt_io_t *io, hyq_sensors_t *s)
{
    ckpt_io_f32(io, s->q, HYQ_NUM_JOINTS);
    ckpt_io_f32(io, s->qd, HYQ_NUM_JOINTS);
    ckpt_io_f32(io, s->grf, HYQ_NUM_LEGS);
    ckpt_io_f32(io, s->trunk_rpy, 3);
    ckpt_io_f32(io, s->trunk_omega, 3);
    ckpt_io_f32(io, &s->trunk_z, 1);
    ckpt_io_f32(io, &s->trunk_zd, 1);
    ckpt_io_u32(io, &s->fresh, 1);
    ckpt_io_f32(io, s->tau, HYQ_NUM_JOINTS);
}

static void nodes_io(ckpt_io_t *io, can_sim_nodes_t *n)
{
    endpoint_io(io, &n->ep);
    ckpt_io_f32(io, n->cmd.tau, HYQ_NUM_JOINTS);
    ckpt_io_u32(io, &n->cmd_legs, 1);
    ckpt_io_u32(io, &n->tick, 1);
    ckpt_io_int(io, &n->synced, 1);
    ckpt_io_int(io, &n->armed, 1);
    ckpt_io_int(io, &n->shutdown, 1);
    ckpt_io_u8(io, n->state, HYQ_CAN_NUM_NODES);
    ckpt_io_u8(io, n->fault, HYQ_CAN_NUM_NODES);
    ckpt_io_u32(io, &n->timeouts_at_arm, 1);
    ckpt_io_u32(io, n->heartbeats, HYQ_CAN_NUM_NODES);
    ckpt_io_u64(io, &n->syncs, 1);
    ckpt_io_u64(io, &n->ticks_caught_up, 1);
    ckpt_io_u64(io, &n->missed_commands, 1);
    ckpt_io_int(io, &n->last_was_sync, 1);
    int peer = (int)n->peer;
    ckpt_io_int(io, &peer, 1);
    if (io->mode == CKPT_IO_READ)
        n->peer = peer;
}

/* The backend's own state: what hal_bus_t, the nodes and the bus carry from tick to tick. */
typedef struct {
    hal_bus_t bus;
    can_sim_nodes_t nodes;
    can_vbus_t vbus;
} vbus_state_t;

static void vbus_state_io(ckpt_io_t *io, void *state)
{
    vbus_state_t *v = state;
    hal_bus_t *b = &v->bus;
    endpoint_io(io, &b->ep);
    ckpt_io_u32(io, &b->tick, 1);
    ckpt_io_u8(io, b->node_state, HYQ_CAN_NUM_NODES);
    ckpt_io_u8(io, b->node_fault, HYQ_CAN_NUM_NODES);
    ckpt_io_u64(io, &b->node_stats[0][0], HYQ_CAN_NUM_NODES * HYQ_CAN_NUM_STAT_KINDS);
    ckpt_io_u32(io, &b->node_stat_wire[0][0], HYQ_CAN_NUM_NODES * HYQ_CAN_NUM_STAT_KINDS);
    ckpt_io_u32(io, b->node_stat_seen, HYQ_CAN_NUM_NODES);
    ckpt_io_u32(io, &b->heartbeats, 1);
    ckpt_io_u32(io, &b->ctrl_heartbeats, 1);
    ckpt_io_u64(io, &b->rtt_n, 1);
    ckpt_io_u64(io, &b->rtt_sum_us, 1);
    ckpt_io_u64(io, &b->rtt_max_us, 1);
    ckpt_io_u64(io, &b->timeouts, 1);
    sensors_io(io, &b->last);
    ckpt_io_u32(io, &b->silent_ticks, 1);
    ckpt_io_u64(io, &b->ticks_degraded, 1);
    ckpt_io_u64(io, &b->ticks_silent, 1);
    ckpt_io_int(io, &b->bus_off, 1);
    ckpt_io_int(io, &b->finished, 1);
    ckpt_io_int(io, &b->sim_dead, 1);
    ckpt_io_int(io, &b->faults.n_faults, 1);
    for (int i = 0; i < HAL_HEALTH_MAX_FAULTS; i++) {
        ckpt_io_u8(io, &b->faults.faults[i].code, 1);
        ckpt_io_u32(io, &b->faults.faults[i].tick, 1);
    }
    health_io(io, &b->tr.health);
    health_io(io, &b->peer.health);
    nodes_io(io, &v->nodes);
    for (int d = 0; d < 2; d++) {
        for (unsigned i = 0; i < CAN_VBUS_DEPTH; i++)
            frame_io(io, &v->vbus.to[d].q[i]);
        ckpt_io_u32(io, &v->vbus.to[d].head, 1);
        ckpt_io_u32(io, &v->vbus.to[d].count, 1);
    }
    ckpt_io_u64(io, &v->vbus.now_us, 1);
}

static int not_carried(hal_t *h, const hal_bus_t *b)
{
    const char *why = b->auth || b->nodes_auth ? "--bus-auth (the MAC contexts are not carried)"
                    : b->ff.any || b->replay_n ? "injected bus faults (their streams are not carried)" : NULL;
    if (!why)
        return 0;
    snprintf(h->error, sizeof(h->error), "--hal=vbus cannot be checkpointed with %s", why);
    return -ENOTSUP;
}

long bus_checkpoint_save(hal_t *h, uint8_t *buf, size_t len)
{
    hal_bus_t *b = h->priv;
    if (not_carried(h, b) != 0)
        return -ENOTSUP;
    static vbus_state_t v;   /* large (the bus's queues): static, the program is one trial */
    v.bus = *b;
    v.nodes = b->nodes;
    v.vbus = *b->vbus;
    return hal_sim_checkpoint_save(h, b->nodes.sim, vbus_state_io, &v, buf, len);
}

int bus_checkpoint_restore(hal_t *h, const uint8_t *buf, size_t len)
{
    hal_bus_t *b = h->priv;
    if (not_carried(h, b) != 0)
        return -ENOTSUP;
    static vbus_state_t v;   /* read into a copy: the backend stays as it is if refused */
    v.bus = *b;
    v.nodes = b->nodes;
    v.vbus = *b->vbus;
    if (hal_sim_checkpoint_restore(h, b->nodes.sim, vbus_state_io, &v, buf, len) != 0)
        return -EINVAL;
    /* Only the carried fields: the pointers (transports, bus, simulator, log) stay this process's. */
    b->ep = v.bus.ep;
    b->tick = v.bus.tick;
    memcpy(b->node_state, v.bus.node_state, sizeof(b->node_state));
    memcpy(b->node_fault, v.bus.node_fault, sizeof(b->node_fault));
    memcpy(b->node_stats, v.bus.node_stats, sizeof(b->node_stats));
    memcpy(b->node_stat_wire, v.bus.node_stat_wire, sizeof(b->node_stat_wire));
    memcpy(b->node_stat_seen, v.bus.node_stat_seen, sizeof(b->node_stat_seen));
    b->heartbeats = v.bus.heartbeats;
    b->ctrl_heartbeats = v.bus.ctrl_heartbeats;
    b->rtt_n = v.bus.rtt_n;
    b->rtt_sum_us = v.bus.rtt_sum_us;
    b->rtt_max_us = v.bus.rtt_max_us;
    b->timeouts = v.bus.timeouts;
    b->last = v.bus.last;
    b->silent_ticks = v.bus.silent_ticks;
    b->ticks_degraded = v.bus.ticks_degraded;
    b->ticks_silent = v.bus.ticks_silent;
    b->bus_off = v.bus.bus_off;
    b->finished = v.bus.finished;
    b->sim_dead = v.bus.sim_dead;
    b->faults = v.bus.faults;
    b->tr.health = v.bus.tr.health;
    b->peer.health = v.bus.peer.health;
    b->nodes = v.nodes;             /* its sim pointer is b->nodes.sim, restored above */
    memcpy(b->vbus->to, v.vbus.to, sizeof(b->vbus->to));
    b->vbus->now_us = v.vbus.now_us;
    return 0;
}
