/* can_frame_faults.c - frame-level fault injection (see can_frame_faults.h). */
#include "can_frame_faults.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "can/hyq_can.h"
#include "rng.h"
#include "hyq_can_map.h"

void can_ff_init(can_ff_t *ff, uint64_t seed)
{
    memset(ff, 0, sizeof(*ff));
    ff->rng = seed ^ 0x6672616d65ull; /* "frame": apart from the simulator's and hal_fault's streams */
    ff->kill_at = UINT32_MAX;
}

/* The frame injector's own seeded stream (splitmix64, firmware/rng.h). */
static double uniform(can_ff_t *ff) { return rng_splitmix64_uniform(&ff->rng); }

static uint32_t to_tick(double s, double tick_s)
{
    const double t = floor(s / tick_s + 0.5);
    return t >= 4294967295.0 ? UINT32_MAX - 1u : (uint32_t)t;
}

int can_ff_add(can_ff_t *ff, const hal_fault_spec_t *f, double tick_s)
{
    switch (f->kind) {
    case HAL_FAULT_CORRUPT: ff->corrupt = f->prob; break;
    case HAL_FAULT_DROP: ff->drop = f->prob; break;
    case HAL_FAULT_DUP: ff->dup = f->prob; break;
    case HAL_FAULT_BUSOFF:
        ff->busoff_from = to_tick(f->at_s, tick_s);
        ff->busoff_to = to_tick(f->at_s + f->for_s, tick_s);
        break;
    case HAL_FAULT_KILL_SIM: ff->kill_at = to_tick(f->at_s, tick_s); break;
    case HAL_FAULT_REPLAY:
        ff->replay_from = to_tick(f->at_s, tick_s);
        ff->replay_to = to_tick(f->at_s + f->for_s, tick_s);
        if (ff->replay_from < CAN_FF_REPLAY_DEPTH)
            ff->replay_from = CAN_FF_REPLAY_DEPTH; /* something to record first */
        break;
    default: return -ENOTSUP;
    }
    ff->any = 1;
    return 0;
}

int can_ff_filter(can_ff_t *ff, hyq_can_frame_t *f)
{
    if (!ff->any || f->id == HYQ_CAN_SYNC_FRAME_ID || f->id == HYQ_CAN_ARM_FRAME_ID)
        return 1;
    /* one draw per kind and frame, whatever the outcome: the stream does not
     * depend on which faults fired before */
    const double u_drop = uniform(ff), u_dup = uniform(ff), u_corrupt = uniform(ff), u_bit = uniform(ff);
    if (u_drop < ff->drop) {
        ff->counts.dropped++;
        return 0;
    }
    if (u_corrupt < ff->corrupt && f->len > 0) {
        const unsigned bit = (unsigned)(u_bit * 8.0 * f->len);
        f->data[bit / 8u] ^= (uint8_t)(1u << (bit % 8u));
        ff->counts.corrupted++;
    }
    if (u_dup < ff->dup) {
        ff->counts.duplicated++;
        return 2;
    }
    return 1;
}

int can_ff_bus_off(const can_ff_t *ff, uint32_t tick)
{
    return tick >= ff->busoff_from && tick < ff->busoff_to;
}

int can_ff_sim_dead(const can_ff_t *ff, uint32_t tick)
{
    return tick >= ff->kill_at;
}

void can_ff_record(can_ff_t *ff, uint32_t tick, const hyq_can_frame_t *f)
{
    const int idx = hyq_can_msg_index(f->id);
    if (ff->replay_from == ff->replay_to || idx < 0 || 
        hyq_can_msg_cycle_ms(idx) != HYQ_CAN_TICK_MS || tick >= ff->replay_from ||
        tick + CAN_FF_REPLAY_DEPTH < ff->replay_from)
        return;
    if (ff->rec[idx].n < CAN_FF_REPLAY_DEPTH)
        ff->rec[idx].f[ff->rec[idx].n++] = *f;
}

int can_ff_replay(can_ff_t *ff, uint32_t tick, int to_nodes, hyq_can_frame_t *out, int max)
{
    if (tick < ff->replay_from || tick >= ff->replay_to)
        return 0;
    int k = 0;
    const uint32_t turn = tick - ff->replay_from;
    for (int idx = 0; idx < (int)HYQ_CAN_NUM_MESSAGES; idx++) {
        const uint32_t n = ff->rec[idx].n;
        if (n == 0 || (hyq_can_msg_sender(idx) == HYQ_CAN_NODE_CTRL) != (to_nodes != 0))
            continue;
        for (uint32_t i = 0; i < CAN_FF_REPLAY_PER_TICK && k < max; i++, k++)
            out[k] = ff->rec[idx].f[(CAN_FF_REPLAY_PER_TICK * turn + i) % n];
    }
    ff->counts.replayed += (uint64_t)k;
    return k;
}
