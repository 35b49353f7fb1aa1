/* tick_loop.c - the tick loop of one trial (see trial.h): every control tick,
 * read the sensors, step the controller, log the tick, update the metrics,
 * send the command; until the trial's end, a fall, a HAL error or a signal. */
#include "trial.h"

#include <math.h>
#include <stdio.h>
#include <sys/resource.h>

#include "hyq_timing.h"
#include "program.h"
#include "progress.h"
#include "tick_record.h"
#include "trial_checkpoint.h"
#include "trial_summary.h"

/* Where the metrics measure: the test phase of a trial, and its part from
 * 1 s after the disturbance on (lost_gait, docs/experiment.md); the reference
 * trot after its start-up ramp. */
void trial_start_metrics(const trial_t *t, trial_metrics_t *m)
{
    const hyq_ctrl_config_t *c = &t->opt->cfg;
    const uint64_t total_ticks = trial_total_ticks(t->opt);
    const double t_test0 = (c->schedule.train_ticks + c->schedule.closing_ticks) * HYQ_TICK_S;
    const double t_end = total_ticks * HYQ_TICK_S;
    const double t_after = (c->delay_start_tick + c->delay_len_ticks) * HYQ_TICK_S + LOST_GAIT_SETTLE_S;
    if (c->mode == CTRL_MODE_TRIAL)
        metrics_init(m, HYQ_TICK_S, (double)c->trot.freq_hz, t_test0, t_end, fmax(t_after, t_test0),
                     t_test0, t_end);
    else
        metrics_init(m, HYQ_TICK_S, (double)c->trot.freq_hz, c->trot.ramp_s + 1.0, t_end, t_end, 0.0,
                     0.0);
    metrics_set_height_ref(m, (double)c->trunk.z_des);
}

/* One control tick.  0 to go on, 1 after a fall, -errno from the HAL. */
static int tick_once(trial_t *t, uint64_t tick)
{
    const hyq_ctrl_config_t *c = &t->opt->cfg;
    hyq_sensors_t sensors;
    hyq_command_t cmd;
    uint64_t now_us = 0;
    const double t_hal0 = wall_seconds();
    int rc = hal_read_sensors(&t->hal, &sensors, &now_us);
    if (rc != 0)
        return rc;
    /* --latency-trace: what the network process does this tick, from its row */
    const latency_trace_t *trace = &t->opt->trace;
    net_link_tick_t net;
    if (trace->rows > 0)
        net = latency_trace_tick(trace, t->opt->latency_trace_offset, tick);
    const double step_t0 = wall_seconds();
    hyq_ctrl_step_link(&t->ctrl, &sensors, now_us, trace->rows > 0 ? &net : NULL, &cmd);
    const double step_t1 = wall_seconds(), step_us = (step_t1 - step_t0) * 1e6;
    t->step_sum_us += step_us;
    if (step_us > t->step_max_us)
        t->step_max_us = step_us;
    t->overruns += step_us > 1e6 / HYQ_TICK_HZ; /* the whole tick's budget */
    const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&t->ctrl);
    double pos[3] = { 0, 0, sensors.trunk_z }, rpy[3];
    for (int k = 0; k < 3; k++)
        rpy[k] = sensors.trunk_rpy[k];
    const int truth = hal_ground_truth(&t->hal, pos, rpy) == 0; /* -ENOTSUP over a bus: the IMU's values stay */
    uint16_t limited_mask;
    const int32_t limited = hal_actuator_limited(&t->hal, &limited_mask) == 0 ? (int32_t)limited_mask : -1;
    const double time_s = tick * HYQ_TICK_S;
    const double log_t0 = wall_seconds();
    hyq_tick_t rec;
    tick_record(&rec, tick, tel, &sensors, pos, rpy, limited);
    trial_log_tick(t->log, (int64_t)llround(time_s * 1e6), &rec);
    if (t->tele)
        lcm_telemetry_tick(t->tele, &rec);
    if (t->rerun)
        trial_log_tick(rerun_sidecar_log(t->rerun), (int64_t)llround(time_s * 1e6), &rec);
    const double met_t0 = wall_seconds();
    const int net_ran = c->mode == CTRL_MODE_TRIAL && tick >= c->schedule.warmup_ticks;
    const int fell = metrics_tick(&t->metrics, time_s, tel, net_ran, sensors.grf, pos, rpy, truth, limited);
    const double hal_t1 = wall_seconds();
    rc = hal_write_command(&t->hal, &cmd);
    const double t_end = wall_seconds();
    t->ctrl_s += step_t1 - step_t0;
    t->log_s += met_t0 - log_t0;
    t->metrics_s += hal_t1 - met_t0;
    t->hal_s += (step_t0 - t_hal0) + (log_t0 - step_t1) + (t_end - hal_t1); /* sense, ground truth, step */
    return rc != 0 ? rc : fell;
}

static double process_cpu_seconds(void)
{
    struct rusage ru;
    if (getrusage(RUSAGE_SELF, &ru) != 0)
        return NAN;
    return (double)(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-6 * (double)(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

static void show_progress(progress_t *p, const trial_t *t, uint64_t tick, uint64_t total_ticks)
{
    const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&t->ctrl);
    const char *phase =
        t->opt->cfg.mode == CTRL_MODE_TRIAL && tel->phase < 3 ? TRIAL_PHASE_NAMES[tel->phase] : "target";
    char label[96];
    snprintf(label, sizeof(label), "t=%6.1f s  %-7s", tick * HYQ_TICK_S, phase);
    progress_update(p, (double)tick / (double)total_ticks, label);
}

void trial_run(trial_t *t)
{
    const uint64_t total_ticks = trial_total_ticks(t->opt);
    if (!t->resumed)
        trial_start_metrics(t, &t->metrics);
    progress_t prog;
    progress_init(&prog, t->opt->quiet);
    pacer_start(&t->pacer, HYQ_TICK_S);
    const double cpu0 = process_cpu_seconds();
    uint64_t tick = t->start_tick;
    const ctrl_options_t *o = t->opt;
    while (t->next_checkpoint < o->n_checkpoints && o->checkpoint_ticks[t->next_checkpoint] <= tick)
        t->next_checkpoint++;   /* a resumed trial: those are behind it */
    for (; tick < total_ticks && !program_stop_signal(); tick++) {
        if (t->next_checkpoint < o->n_checkpoints && o->checkpoint_ticks[t->next_checkpoint] == tick) {
            if (trial_checkpoint_write(t, tick) != 0) {
                t->checkpoint_failed = 1;
                break;
            }
            if (++t->next_checkpoint == o->n_checkpoints && o->checkpoint_stop)
                break;   /* a prefix: the rest is for its forks */
        }
        const int rc = tick_once(t, tick);
        if (rc < 0) {
            t->hal_error = rc;
            break;
        }
        if (t->opt->realtime)
            pacer_wait(&t->pacer, tick + 1);
        if (rc == 1) { /* fell: this tick counts */
            tick++;
            break;
        }
        if (tick % HYQ_TICK_HZ == 0) /* once a second */
            show_progress(&prog, t, tick, total_ticks);
    }
    progress_end(&prog);
    t->ticks = tick;
    t->wall_s = wall_seconds() - prog.start_wall;
    t->cpu_s = process_cpu_seconds() - cpu0;
}
