/*
 * hyq_ctrl - runs the HyQ controller against a HAL backend for one trial.
 *
 *   ./hyq_ctrl --hal=ode                      the paper's trial (train/closing/test, PSE)
 *   ./hyq_ctrl --hal=ode --mode=target        the reference controller only
 *
 * Writes DIR/summary.json and DIR/trial.lcmlog (an LCM event log), and the
 * figures unless --no-plots.  Bad input: one line on stderr, exit status 2.
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "controller.h"
#include "hal.h"
#include "hal_fault.h"
#include "hyq_timing.h"
#include "json_out.h"
#include "lcm_telemetry.h"
#include "options.h"
#include "program.h"
#include "progress.h"
#include "tick_record.h"
#include "trial_log.h"
#include "trial_metrics.h"
#include "trial_summary.h"
#include "world.h"

static int mkdir_p(const char *path)
{
    char tmp[PATH_MAX];
    snprintf(tmp, sizeof(tmp), "%s", path);
    for (char *p = tmp + 1; *p; p++) {
        if (*p == '/') {
            *p = '\0';
            if (mkdir(tmp, 0777) != 0 && errno != EEXIST)
                return -1;
            *p = '/';
        }
    }
    return (mkdir(tmp, 0777) != 0 && errno != EEXIST) ? -1 : 0;
}

int main(int argc, char **argv)
{
    static ctrl_options_t o; /* its option table points into it */
    int rc = ctrl_options_parse(&o, argc, argv);
    if (rc != 0)
        return rc == 1 ? 0 : 2;
    hyq_ctrl_config_t cfg = o.cfg;
    world_options_t world = o.world;
    char err[512];

    static hyq_ctrl_t ctrl; /* large (the network's P matrix); static storage, not the stack */
    rc = hyq_ctrl_init(&ctrl, &cfg);
    if (rc != 0) {
        fprintf(stderr, "hyq_ctrl: inconsistent controller configuration (%s)\n", strerror(-rc));
        return 2;
    }
    hal_t hal;
    rc = hal_open(&hal, o.hal_spec, &world);
    if (rc != 0) {
        char spec[200]; /* bad input is one line, whatever it contained (found by test_faults_bus.py) */
        snprintf(spec, sizeof(spec), "%s", o.hal_spec);
        for (char *c = spec; *c; c++)
            *c = (*c == '\n' || *c == '\r') ? ' ' : *c;
        for (char *c = hal.error; *c; c++)
            *c = (*c == '\n' || *c == '\r') ? ' ' : *c;
        fprintf(stderr, "hyq_ctrl: --hal=%s: %s\n", spec, hal.error);
        return 2;
    }
    if (o.n_faults > 0) {
        hal_t inner = hal;
        if (hal_fault_wrap(&hal, &inner, o.faults, o.n_faults, world.seed, 1.0 / HYQ_TICK_HZ) != 0) {
            fprintf(stderr, "hyq_ctrl: %s\n", hal.error);
            hal_close(&inner);
            return 2;
        }
    }
    if (mkdir_p(o.out_dir) != 0) {
        fprintf(stderr, "hyq_ctrl: --out: cannot create %s: %s\n", o.out_dir, strerror(errno));
        hal_close(&hal);
        return 2;
    }
    char path[PATH_MAX + 32];
    snprintf(path, sizeof(path), "%s/trial.lcmlog", o.out_dir);
    trial_log_t *log = trial_log_open(path, err, sizeof(err));
    if (!log) {
        fprintf(stderr, "hyq_ctrl: --out: %s\n", err);
        hal_close(&hal);
        return 2;
    }
    static char json[16384];
    json_out_t j;
    json_init(&j, json, sizeof(json));
    json_begin_object(&j, NULL);
    ctrl_options_json(&j, &o, 0);
    json_end_object(&j);
    trial_log_json(log, "HYQ_TRIAL", 0, json);
    lcm_telemetry_t *tele = NULL;
    if (o.lcm_url) {
        tele = lcm_telemetry_open(o.lcm_url, err, sizeof(err));
        if (!tele) {
            fprintf(stderr, "hyq_ctrl: --lcm-url: %s\n", err);
            trial_log_close(log);
            hal_close(&hal);
            return 2;
        }
        lcm_telemetry_json(tele, "HYQ_TRIAL", 0, json);
    }

    program_catch_signals();

    const double dt = 1.0 / HYQ_TICK_HZ;
    const uint64_t total_ticks = (uint64_t)llround(o.duration_s * HYQ_TICK_HZ);
    const double t_test0 = (cfg.schedule.train_ticks + cfg.schedule.closing_ticks) * dt;
    const double t_end = total_ticks * dt;
    trial_metrics_t m;
    if (cfg.mode == CTRL_MODE_TRIAL)
        metrics_init(&m, dt, (double)cfg.trot.freq_hz, t_test0, t_end, t_test0, t_end);
    else /* the reference trot: measure after the start-up ramp */
        metrics_init(&m, dt, (double)cfg.trot.freq_hz, cfg.trot.ramp_s + 1.0, t_end, 0.0, 0.0);

    progress_t prog;
    progress_init(&prog, o.quiet);
    hyq_sensors_t sensors;
    hyq_command_t cmd;
    hyq_tick_t rec;
    uint64_t tick = 0;
    int hal_error = 0;
    double step_sum_us = 0.0, step_max_us = 0.0;
    uint64_t overruns = 0;
    for (; tick < total_ticks && !program_stop_signal(); tick++) {
        uint64_t now_us = 0;
        if ((rc = hal_read_sensors(&hal, &sensors, &now_us)) != 0) {
            hal_error = rc;
            break;
        }
        const double step_t0 = wall_seconds();
        hyq_ctrl_step(&ctrl, &sensors, now_us, &cmd);
        const double step_us = (wall_seconds() - step_t0) * 1e6;
        step_sum_us += step_us;
        if (step_us > step_max_us)
            step_max_us = step_us;
        overruns += step_us > 1e6 / HYQ_TICK_HZ; /* the whole tick's budget */
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&ctrl);
        double pos[3] = { 0, 0, sensors.trunk_z }, rpy[3];
        for (int k = 0; k < 3; k++)
            rpy[k] = sensors.trunk_rpy[k];
        (void)hal_ground_truth(&hal, pos, rpy); /* -ENOTSUP over a bus: the IMU's values stay */
        const double t = tick * dt;

        tick_record(&rec, tick, tel, &sensors, pos, rpy);
        trial_log_tick(log, (int64_t)llround(t * 1e6), &rec);
        if (tele)
            lcm_telemetry_tick(tele, &rec);

        const int net_ran = cfg.mode == CTRL_MODE_TRIAL && tick >= cfg.schedule.warmup_ticks;
        const int fell = metrics_tick(&m, t, tel, net_ran, sensors.grf, pos, rpy);
        if ((rc = hal_write_command(&hal, &cmd)) != 0) {
            hal_error = rc;
            break;
        }
        if (fell) {
            tick++;
            break;
        }
        if (tick % HYQ_TICK_HZ == 0) { /* once a second */
            char label[96];
            const char *ph = cfg.mode == CTRL_MODE_TRIAL && tel->phase < 3 ? TRIAL_PHASE_NAMES[tel->phase] : "target";
            snprintf(label, sizeof(label), "t=%6.1f s  %-7s", t, ph);
            progress_update(&prog, (double)tick / (double)total_ticks, label);
        }
    }
    progress_end(&prog);
    const double wall = wall_seconds() - prog.start_wall;
    const double sim_s = tick * dt;

    json_init(&j, json, sizeof(json));
    json_begin_object(&j, NULL);
    ctrl_options_json(&j, &o, 1);
    json_number(&j, "simulated_s", sim_s);
    json_int(&j, "ticks", (long long)tick);
    json_number(&j, "wall_s", wall);
    json_number(&j, "realtime_factor", wall > 0 ? sim_s / wall : NAN);
    /* Controller compute per tick (wall clock, hyq_ctrl_step alone). */
    json_number(&j, "tick_time_mean_us", tick ? step_sum_us / (double)tick : NAN);
    json_number(&j, "tick_time_max_us", step_max_us);
    json_int(&j, "deadline_overruns", (long long)overruns);
    json_bool(&j, "fell", m.fell);
    json_number(&j, "fall_time_s", m.fall_time_s);
    json_bool(&j, "interrupted", program_stop_signal() != 0);
    if (hal_error)
        json_string(&j, "hal_error", strerror(-hal_error));
    summary_controller_faults(&j, &ctrl.safety, dt);
    hal_health_t hh;
    if (hal_health(&hal, &hh) == 0)
        summary_hal_health(&j, &hh, dt);
    if (o.n_faults > 0) {
        hal_fault_counts_t fc;
        hal_fault_counts(&hal, &fc);
        summary_injected(&j, &fc, &o.fault_args);
    }
    summary_phases(&j, cfg.mode == CTRL_MODE_TRIAL ? &cfg.schedule : NULL, dt);
    json_begin_object(&j, "nrmse");
    for (int p = 0; p < 3; p++)
        json_number(&j, TRIAL_PHASE_NAMES[p], metrics_nrmse(&m, p));
    json_string(&j, "definition", "sqrt(mean over ticks and the 16 outputs of (target - prediction)^2) / (max - min of all 16 targets during training)");
    json_end_object(&j);
    json_begin_object(&j, "disturbance");
    json_number(&j, "start_s", cfg.delay_start_tick * dt);
    json_int(&j, "ticks", (long long)cfg.delay_ticks);
    json_number(&j, "duration_s", cfg.delay_len_ticks * dt);
    json_end_object(&j);
    json_begin_object(&j, "gait");
    json_number(&j, "target_freq_hz", (double)cfg.trot.freq_hz);
    json_number(&j, "test_freq_hz", metrics_freq_hz(&m));
    json_number(&j, "freq_window_start_s", m.freq_t0);
    json_number(&j, "phase_drift_rad", metrics_phase_drift_rad(&m));
    json_number(&j, "swing_fraction", metrics_swing_fraction(&m));
    /* Trotting: the feet really leave the ground (a trot of duty D leaves each
     * foot unloaded ~(1 - D) of the time) at the commanded frequency. */
    const double f_meas = metrics_freq_hz(&m), swing = metrics_swing_fraction(&m);
    json_bool(&j, "trotting", !m.fell && isfinite(f_meas) && fabs(f_meas - (double)cfg.trot.freq_hz) < 0.05 * (double)cfg.trot.freq_hz &&
                                  swing > 0.5 * (1.0 - cfg.trot.duty));
    json_end_object(&j);
    json_string(&j, "log", "trial.lcmlog");
    json_end_object(&j);
    trial_log_json(log, "HYQ_SUMMARY", (int64_t)llround(sim_s * 1e6), json);
    trial_log_close(log);
    if (tele) {
        lcm_telemetry_json(tele, "HYQ_SUMMARY", (int64_t)llround(sim_s * 1e6), json);
        lcm_telemetry_close(tele);
    }
    hal_close(&hal);

    snprintf(path, sizeof(path), "%s/summary.json", o.out_dir);
    FILE *f = fopen(path, "w");
    if (!f || fprintf(f, "%s\n", json) < 0 || fclose(f) != 0) {
        fprintf(stderr, "hyq_ctrl: cannot write %s: %s\n", path, strerror(errno));
        return 1;
    }
    if (!o.quiet)
        fprintf(stderr, "hyq_ctrl: %s %s, %.1f s simulated in %.2f s (%.0fx real time), %s; %s/summary.json\n",
                cfg.mode == CTRL_MODE_TRIAL ? "trial" : "target trot", cfg.stance == CTRL_STANCE_RSE ? "RSE" : "PSE",
                sim_s, wall, wall > 0 ? sim_s / wall : 0.0,
                m.fell ? "FELL" : "did not fall", o.out_dir);
    if (!o.no_plots && !program_stop_signal()) {
        char python[PATH_MAX], plot_cmd[3 * PATH_MAX];
        program_path(python, sizeof(python), ".venv/bin/python");
        snprintf(plot_cmd, sizeof(plot_cmd), "'%s' -m hyqtools.plot_trial '%s'%s", python, o.out_dir,
                 o.quiet ? " >/dev/null" : "");
        if (system(plot_cmd) != 0)
            fprintf(stderr, "hyq_ctrl: the figures could not be drawn (run: .venv/bin/python -m hyqtools.plot_trial %s)\n", o.out_dir);
    }
    if (hal_error) {
        fprintf(stderr, "hyq_ctrl: HAL error: %s\n", strerror(-hal_error));
        return 1;
    }
    return 0;
}
