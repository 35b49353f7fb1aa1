/*
 * replay_core.c - see replay_core.h.
 */
#include "replay_core.h"

#include <string.h>

void replay_config(const replay_seq_header_t *h, hyq_ctrl_config_t *cfg)
{
    hyq_ctrl_config_default(cfg);
    cfg->mode = h->mode == (uint32_t)CTRL_MODE_TARGET ? CTRL_MODE_TARGET : CTRL_MODE_TRIAL;
    cfg->stance = h->stance == (uint32_t)CTRL_STANCE_RSE ? CTRL_STANCE_RSE : CTRL_STANCE_PSE;
    cfg->schedule.train_ticks = h->train_ticks;
    cfg->schedule.closing_ticks = h->closing_ticks;
    cfg->schedule.test_ticks = h->test_ticks;
    cfg->schedule.warmup_ticks = h->warmup_ticks;
    cfg->delay_start_tick = h->delay_start_tick;
    cfg->delay_len_ticks = h->delay_len_ticks;
    cfg->delay_ticks = h->delay_ticks;
    cfg->elm.hidden = (int)h->hidden;
    cfg->elm.taps = (int)h->taps;
    cfg->elm.seed = h->net_seed;
}

void replay_record_tick(const hyq_ctrl_t *c, const hyq_command_t *cmd, replay_out_tick_t *o)
{
    memset(o, 0, sizeof(*o));
    const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(c);
    o->tick = tel->tick;
    o->phase = tel->phase;
    o->trained = tel->trained;
    o->net_drives = tel->net_drives;
    /* The tick ran the network iff the trial schedule said so (the recorded
     * telemetry has no flag for it; the schedule is the same function). */
    o->net_runs = c->cfg.mode == CTRL_MODE_TRIAL ? trial_schedule_at(&c->cfg.schedule, tel->tick).net_runs : 0u;
    memcpy(o->tau, cmd->tau, sizeof(o->tau));
    memcpy(o->y_pred, tel->y_pred, sizeof(o->y_pred));
    memcpy(o->q_des, tel->q_des, sizeof(o->q_des));
    o->nrmse = tel->nrmse;
}

replay_status_t replay_run(hyq_ctrl_t *c, const replay_io_t *io, int force_target, uint32_t fast_tanh)
{
    replay_seq_header_t h;
    if (io->read(io->ctx, &h, sizeof(h)) != 0)
        return REPLAY_ERR_READ;
    if (h.magic != REPLAY_SEQ_MAGIC)
        return REPLAY_ERR_MAGIC;
    if (force_target)
        h.mode = (uint32_t)CTRL_MODE_TARGET;
    hyq_ctrl_config_t cfg;
    replay_config(&h, &cfg);
    if (hyq_ctrl_init(c, &cfg) != 0)
        return REPLAY_ERR_CONFIG;

    const int counting = io->mark != NULL && io->insns_since != NULL;
    replay_out_header_t oh;
    memset(&oh, 0, sizeof(oh));
    oh.magic = REPLAY_OUT_MAGIC;
    oh.n_ticks = h.n_ticks;
    oh.ctrl_state_bytes = (uint32_t)sizeof(hyq_ctrl_t);
    oh.counts_insns = counting ? 1u : 0u;
    oh.fast_tanh = fast_tanh;
    if (io->write(io->ctx, &oh, sizeof(oh)) != 0)
        return REPLAY_ERR_WRITE;

    for (uint32_t k = 0; k < h.n_ticks; k++) {
        replay_seq_tick_t in;
        if (io->read(io->ctx, &in, sizeof(in)) != 0)
            return REPLAY_ERR_READ;
        const uint64_t now_us = ((uint64_t)in.now_us_hi << 32) | in.now_us_lo;
        hyq_command_t cmd;
        replay_out_tick_t out;
        const uint32_t m = counting ? io->mark(io->ctx) : 0u;
        hyq_ctrl_step(c, &in.sensors, now_us, &cmd);
        const uint32_t insns = counting ? io->insns_since(io->ctx, m) : 0u;
        replay_record_tick(c, &cmd, &out);
        out.insns = insns;
        if (io->write(io->ctx, &out, sizeof(out)) != 0)
            return REPLAY_ERR_WRITE;
    }
    return REPLAY_OK;
}
