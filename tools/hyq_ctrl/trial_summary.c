/* trial_summary.c - summary.json of a trial and the run's report (see trial.h). */
#include "trial_summary.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "hyq_timing.h"
#include "program.h"
#include "trial.h"

const char *const TRIAL_PHASE_NAMES[3] = { "train", "closing", "test" };

static void fault_entry(json_out_t *j, unsigned code, long long tick, double dt)
{
    json_int(j, "code", (long long)code);
    json_string(j, "name", hyq_fault_name(code));
    json_int(j, "tick", tick);
    json_number(j, "t", (double)tick * dt);
}

void summary_controller_faults(json_out_t *j, const safety_t *s, double dt)
{
    /* Codes: firmware/fault_codes.h, docs/faults.md. */
    json_begin_array(j, "faults");
    if (s->trips > 0 || s->latched) {
        json_begin_object(j, NULL);
        fault_entry(j, (unsigned)s->fault, (long long)s->fault_tick, dt);
        json_bool(j, "latched", s->latched);
        json_end_object(j);
    }
    json_end_array(j);
    json_bool(j, "safe_mode", s->latched);
}

void summary_hal_health(json_out_t *j, const hal_health_t *hh, double dt)
{
    /* The valve watchdog (CMD_TIMEOUT) and, over the bus, BUS_OFF / FRAME_ERRORS /
     * SIM_LOST, each with its first tick. */
    json_begin_object(j, "hal_health");
    json_begin_array(j, "faults");
    for (int i = 0; i < hh->n_faults; i++) {
        json_begin_object(j, NULL);
        fault_entry(j, hh->faults[i].code, (long long)hh->faults[i].tick, dt);
        if (hh->faults[i].reported_by) /* a node's heartbeat said so: not seen here */
            json_string(j, "reported_by", hh->faults[i].reported_by);
        json_end_object(j);
    }
    json_end_array(j);
    if (hh->valve_timeouts >= 0)
        json_int(j, "valve_timeouts", (long long)hh->valve_timeouts);
    const struct { const char *key; uint64_t v; } counters[] = {
        { "frames_rejected", hh->frames_rejected },     { "frames_lost", hh->frames_lost },
        { "ticks_degraded", hh->ticks_degraded },       { "ticks_silent", hh->ticks_silent },
        { "frames_corrupted", hh->frames_corrupted },   { "frames_dropped", hh->frames_dropped },
        { "frames_duplicated", hh->frames_duplicated }, { "busoff_ticks", hh->busoff_ticks },
        { "frames_replayed", hh->frames_replayed },
    };
    for (size_t i = 0; i < sizeof(counters) / sizeof(counters[0]); i++)
        json_int(j, counters[i].key, (long long)counters[i].v);
    if (hh->n_rx > 0) { /* every received frame by outcome, at both ends of the bus */
        json_begin_object(j, "received");
        for (int end = 0; end < 2; end++) {
            json_begin_object(j, end == 0 ? "controller" : "nodes");
            for (int i = 0; i < hh->n_rx; i++)
                json_int(j, hh->rx[i].name, (long long)(end == 0 ? hh->rx[i].ctrl : hh->rx[i].nodes));
            json_end_object(j);
        }
        json_end_object(j);
        json_bool(j, "bus_authenticated", hh->bus_authenticated);
        json_begin_array(j, "bus_states"); /* every CAN controller state change, own or reported */
        for (int i = 0; i < hh->n_bus_states; i++) {
            json_begin_object(j, NULL);
            json_int(j, "tick", (long long)hh->bus_states[i].tick);
            json_number(j, "t", (double)hh->bus_states[i].tick * dt);
            json_string(j, "state", hh->bus_states[i].state);
            json_string(j, "source", hh->bus_states[i].source);
            json_bool(j, "plausible", hh->bus_states[i].plausible);
            json_end_object(j);
        }
        json_end_array(j);
    }
    json_end_object(j);
}

void summary_injected(json_out_t *j, const hal_fault_counts_t *fc, const cli_list_t *specs)
{
    json_begin_object(j, "injected");
    json_begin_array(j, "specs");
    for (int i = 0; i < specs->n; i++)
        json_string(j, NULL, specs->items[i]);
    json_end_array(j);
    const struct { const char *key; uint64_t v; } counters[] = {
        { "sensors_dropped", fc->sensors_dropped },         { "commands_dropped", fc->commands_dropped },
        { "sensors_duplicated", fc->sensors_duplicated },   { "commands_delayed", fc->commands_delayed },
        { "sensor_ticks_frozen", fc->sensor_ticks_frozen }, { "sensor_ticks_nan", fc->sensor_ticks_nan },
        { "push_ticks", fc->push_ticks },
    };
    for (size_t i = 0; i < sizeof(counters) / sizeof(counters[0]); i++)
        json_int(j, counters[i].key, (long long)counters[i].v);
    json_end_object(j);
}

void summary_phases(json_out_t *j, const trial_schedule_t *s, double dt)
{
    json_begin_object(j, "phases");
    if (s) {
        double t0 = 0.0;
        const uint32_t lens[3] = { s->train_ticks, s->closing_ticks, s->test_ticks };
        for (int p = 0; p < 3; p++) {
            json_begin_array(j, TRIAL_PHASE_NAMES[p]);
            json_number(j, NULL, t0);
            json_number(j, NULL, t0 + lens[p] * dt);
            json_end_array(j);
            t0 += lens[p] * dt;
        }
    }
    json_end_object(j);
}

/* The world the trial ran in: the spread's draws (docs/experiment.md, "World
 * spread") or the nominal values, and the network's seed. */
static void summary_world(json_out_t *j, const ctrl_options_t *o)
{
    const world_options_t *w = &o->world;
    json_begin_object(j, "world");
    json_bool(j, "spread", w->spread);
    json_int(j, "net_seed", (long long)o->cfg.elm.seed);
    json_number(j, "friction_mu", w->friction_mu);
    json_number(j, "contact_stiffness_n_m", w->contact_stiffness);
    json_number(j, "contact_damping_n_s_m", w->contact_damping);
    json_number(j, "grf_noise_n", w->grf_noise_std);
    json_number(j, "init_joint_perturb_rad", w->init_perturb);
    json_number(j, "init_drop_m", w->init_drop);
    json_number(j, "init_roll_rad", w->init_roll);
    json_number(j, "init_pitch_rad", w->init_pitch);
    json_begin_array(j, "init_vel_m_s");
    for (int k = 0; k < 3; k++)
        json_number(j, NULL, w->init_vel[k]);
    json_end_array(j);
    json_end_object(j);
}

/* What the failure modes need over the after window (docs/experiment.md,
 * "Metrics"): time at the torque limits, the trunk's height excursions (ground
 * truth), the feet's relative timing; null where not measurable. */
static void summary_failure_measures(json_out_t *j, const trial_metrics_t *m)
{
    const struct gait_window *a = &m->after;
    json_number(j, "after_clamp_share", metrics_clamp_share(a));
    json_number(j, "after_saturation_share", metrics_saturation_share(a));
    json_number(j, "height_setpoint_m", m->height_ref);
    json_number(j, "after_height_excursion_share", metrics_height_excursion_share(a));
    json_number(j, "after_front_hind_phase_rad", metrics_front_hind_phase_rad(a));
    json_number(j, "after_diagonal_phase_rad", metrics_diagonal_phase_rad(a));
}

/* The gait block (docs/experiment.md, "Metrics").  Trotting: the feet really
 * leave the ground (a trot of duty D leaves each foot unloaded ~(1 - D) of the
 * time) at the commanded frequency. */
static void summary_gait(json_out_t *j, const trial_metrics_t *m, const trot_params_t *trot, int trial_mode,
                         const hal_health_t *hh)
{
    json_begin_object(j, "gait");
    json_number(j, "target_freq_hz", (double)trot->freq_hz);
    json_number(j, "duty", (double)trot->duty);
    json_number(j, "test_freq_hz", metrics_freq_hz(m, &m->test));
    json_number(j, "freq_window_start_s", m->test.t0);
    json_number(j, "phase_slip_max_rad", metrics_slip_max_rad(m));
    json_number(j, "phase_slip_final_rad", metrics_slip_final_rad(m));
    json_number(j, "phase_slip_slope_rad_s", metrics_slip_slope_rad_s(m));
    json_number(j, "swing_fraction", metrics_swing_fraction(&m->test));
    json_number(j, "stance_grf_mean_n", metrics_stance_grf_n(&m->test));
    /* Ground truth (--hal=ode): mean horizontal slip speed of a foot on the
     * ground, over the whole trial [mm/s]; null where the backend has none. */
    json_number(j, "foot_slip_mm_s", hh && hh->foot_stance_s > 0 ? 1e3 * hh->foot_slip_m / hh->foot_stance_s : NAN);
    json_bool(j, "trotting", metrics_trotting(m, &m->test, trot->duty));
    if (trial_mode) {
        json_number(j, "after_window_start_s", m->after.t0);
        json_number(j, "after_freq_hz", metrics_freq_hz(m, &m->after));
        json_number(j, "after_swing_fraction", metrics_swing_fraction(&m->after));
        json_bool(j, "lost_gait", !m->fell && !metrics_trotting(m, &m->after, trot->duty));
        summary_failure_measures(j, m);
    }
    json_end_object(j);
}

/* summary.json: the options' head (from the option table), what ran, faults,
 * phases, NRMSE, the disturbance, the gait. */
static void summary_json(json_out_t *j, trial_t *t)
{
    const hyq_ctrl_config_t *c = &t->opt->cfg;
    const trial_metrics_t *m = &t->metrics;
    const double dt = HYQ_TICK_S, sim_s = t->ticks * dt, wall = t->wall_s;
    json_begin_object(j, NULL);
    ctrl_options_json(j, t->opt, CLI_ECHO_SUMMARY);
    json_number(j, "simulated_s", sim_s);
    json_int(j, "ticks", (long long)t->ticks);
    json_number(j, "wall_s", wall);
    json_number(j, "realtime_factor", wall > 0 ? sim_s / wall : NAN);
    /* The same on the process's CPU time: what one core gives, less sensitive
     * to a loaded machine than the wall clock. */
    json_number(j, "cpu_s", t->cpu_s);
    json_number(j, "realtime_factor_cpu", t->cpu_s > 0 ? sim_s / t->cpu_s : NAN);
    json_begin_object(j, "time_shares"); /* of the loop's wall time; "other": the loop itself, progress */
    const double parts[4] = { t->hal_s, t->ctrl_s, t->log_s, t->metrics_s };
    const char *names[4] = { "hal_physics", "controller", "logging", "metrics" };
    double rest = wall;
    for (int k = 0; k < 4; k++) {
        json_number(j, names[k], wall > 0 ? parts[k] / wall : NAN);
        rest -= parts[k];
    }
    json_number(j, "other", wall > 0 ? rest / wall : NAN);
    json_end_object(j);
    /* Controller compute per tick (wall clock, hyq_ctrl_step alone). */
    json_number(j, "tick_time_mean_us", t->ticks ? t->step_sum_us / (double)t->ticks : NAN);
    json_number(j, "tick_time_max_us", t->step_max_us);
    json_int(j, "deadline_overruns", (long long)t->overruns);
    if (t->opt->realtime) { /* --realtime: ticks the backend could not deliver in time */
        json_int(j, "realtime_late_ticks", (long long)t->pacer.late);
        json_number(j, "realtime_max_late_s", t->pacer.max_late_s);
    }
    json_bool(j, "fell", m->fell);
    json_number(j, "fall_time_s", m->fall_time_s);
    json_bool(j, "interrupted", program_stop_signal() != 0);
    if (t->hal_error)
        json_string(j, "hal_error", strerror(-t->hal_error));
    summary_controller_faults(j, &t->ctrl.safety, dt);
    hal_finish(&t->hal); /* the world stops; over the bus the nodes send their final counts */
    hal_health_t hh;
    const int have_health = hal_health(&t->hal, &hh) == 0;
    if (have_health)
        summary_hal_health(j, &hh, dt);
    if (t->opt->n_faults > 0) {
        hal_fault_counts_t fc;
        hal_fault_counts(&t->hal, &fc);
        summary_injected(j, &fc, &t->opt->fault_args);
    }
    summary_phases(j, c->mode == CTRL_MODE_TRIAL ? &c->schedule : NULL, dt);
    json_begin_object(j, "nrmse");
    for (int p = 0; p < 3; p++)
        json_number(j, TRIAL_PHASE_NAMES[p], metrics_nrmse(m, p));
    json_string(j, "definition", "sqrt(mean over ticks and the 16 outputs of (target - prediction)^2) / "
                                 "(max - min of all 16 targets during training)");
    json_end_object(j);
    ctrl_options_realism_json(j, t->opt);
    summary_world(j, t->opt);
    json_begin_object(j, "disturbance");
    json_number(j, "start_s", c->delay_start_tick * dt);
    json_int(j, "ticks", (long long)c->delay_ticks);
    json_number(j, "duration_s", c->delay_len_ticks * dt);
    json_end_object(j);
    summary_gait(j, m, &c->trot, c->mode == CTRL_MODE_TRIAL, have_health ? &hh : NULL);
    if (t->opt->no_log)
        json_null(j, "log");
    else
        json_string(j, "log", "trial.lcmlog");
    json_end_object(j);
}

/* The figures, by hyqtools.plot_trial in the project's venv. */
static void draw_figures(const ctrl_options_t *o)
{
    char python[PATH_MAX], cmd[3 * PATH_MAX];
    program_path(python, sizeof(python), ".venv/bin/python");
    snprintf(cmd, sizeof(cmd), "'%s' -m hyqtools.plot_trial '%s'%s", python, o->out_dir, o->quiet ? " >/dev/null" : "");
    if (system(cmd) != 0)
        fprintf(stderr, "hyq_ctrl: the figures could not be drawn (run: .venv/bin/python -m hyqtools.plot_trial %s)\n",
                o->out_dir);
}

/* DIR/summary.json, atomically: written to a temporary file in DIR,
 * then renamed over the name (rename is atomic): a trial killed while writing
 * leaves no summary.json rather than a cut one. */
static int write_summary(const char *dir, const char *json)
{
    char path[PATH_MAX + 32], tmp[PATH_MAX + 48];
    snprintf(path, sizeof(path), "%s/summary.json", dir);
    snprintf(tmp, sizeof(tmp), "%s/.summary.json.%ld", dir, (long)getpid());
    FILE *f = fopen(tmp, "w");
    int ok = f && fprintf(f, "%s\n", json) >= 0;
    if (f && fclose(f) != 0)
        ok = 0;
    if (!ok || rename(tmp, path) != 0) {
        fprintf(stderr, "hyq_ctrl: cannot write %s: %s\n", path, strerror(errno));
        unlink(tmp);
        return -1;
    }
    return 0;
}

int trial_report(trial_t *t)
{
    const ctrl_options_t *o = t->opt;
    const double sim_s = t->ticks * HYQ_TICK_S;
    json_out_t j;
    json_init(&j, t->json, sizeof(t->json));
    summary_json(&j, t);
    trial_log_json(t->log, "HYQ_SUMMARY", (int64_t)llround(sim_s * 1e6), t->json);
    if (t->tele)
        lcm_telemetry_json(t->tele, "HYQ_SUMMARY", (int64_t)llround(sim_s * 1e6), t->json);
    if (t->rerun)
        trial_log_json(rerun_sidecar_log(t->rerun), "HYQ_SUMMARY", (int64_t)llround(sim_s * 1e6), t->json);
    trial_close(t);
    if (write_summary(o->out_dir, t->json) != 0)
        return 1;
    if (!o->quiet)
        fprintf(stderr, "hyq_ctrl: %s %s, %.1f s simulated in %.2f s (%.0fx real time), %s; %s/summary.json\n",
                o->cfg.mode == CTRL_MODE_TRIAL ? "trial" : "target trot",
                o->cfg.stance == CTRL_STANCE_RSE ? "RSE" : "PSE", sim_s, t->wall_s,
                t->wall_s > 0 ? sim_s / t->wall_s : 0.0, t->metrics.fell ? "FELL" : "did not fall", o->out_dir);
    if (!o->no_plots && !program_stop_signal())
        draw_figures(o);
    if (t->hal_error) {
        fprintf(stderr, "hyq_ctrl: HAL error: %s\n", strerror(-t->hal_error));
        return 1;
    }
    return 0;
}
