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

#include "cli.h"
#include "controller.h"
#include "hal.h"
#include "world.h"
#include "hal_fault.h"
#include "hyq_timing.h"
#include "json_out.h"
#include "lcm_telemetry.h"
#include "progress.h"
#include "trial_log.h"
#include "trial_metrics.h"
#include "trial_summary.h"

typedef struct {
    const char *hal_spec, *out_dir, *urdf, *lcm_url;
    int mode, stance, quiet, no_plots, input_mode;
    double duration_s, speed, train_s, closing_s, test_s, delay_at_s, delay_for_s, freq_hz;
    double grf_noise, alpha, physics_dt, trunk_mass;
    uint64_t seed, delay_ticks, hidden, taps, net_seed;
    int seen_duration;
    cli_list_t faults;
} options_t;

static volatile sig_atomic_t g_stop_signal; /* the only global: set by the signal handler */

static void on_signal(int sig) { g_stop_signal = sig; }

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

/* The repository root: the directory of this executable. */
static void exe_dir(char *buf, size_t len)
{
    ssize_t n = readlink("/proc/self/exe", buf, len - 1);
    if (n <= 0) {
        snprintf(buf, len, ".");
        return;
    }
    buf[n] = '\0';
    char *slash = strrchr(buf, '/');
    if (slash)
        *slash = '\0';
}


static void write_options_json(json_out_t *j, const options_t *o)
{
    json_begin_object(j, NULL);
    json_string(j, "hal", o->hal_spec);
    json_string(j, "mode", o->mode == CTRL_MODE_TRIAL ? "trial" : "target");
    json_string(j, "stance", o->stance == CTRL_STANCE_RSE ? "rse" : "pse");
    json_int(j, "seed", (long long)o->seed);
    json_number(j, "speed_m_s", o->speed);
    json_number(j, "duration_s", o->duration_s);
    json_number(j, "train_s", o->train_s);
    json_number(j, "closing_s", o->closing_s);
    json_number(j, "test_s", o->test_s);
    json_number(j, "delay_at_s", o->delay_at_s);
    json_int(j, "delay_ticks", (long long)o->delay_ticks);
    json_number(j, "delay_for_s", o->delay_for_s);
    json_number(j, "freq_hz", o->freq_hz);
    json_int(j, "hidden", (long long)o->hidden);
    json_int(j, "taps", (long long)o->taps);
    json_number(j, "alpha", o->alpha);
    json_string(j, "input_mode", o->input_mode ? "grf-binary" : "grf");
    json_int(j, "net_seed", (long long)o->net_seed);
    json_number(j, "grf_noise_n", o->grf_noise);
    json_number(j, "trunk_mass_kg", o->trunk_mass);
    json_number(j, "physics_dt", o->physics_dt);
    json_end_object(j);
}

int main(int argc, char **argv)
{
    hyq_ctrl_config_t cfg;
    hyq_ctrl_config_default(&cfg);
    world_options_t world;
    world_options_default(&world);

    char root[PATH_MAX], default_urdf[PATH_MAX + 64];
    exe_dir(root, sizeof(root));
    snprintf(default_urdf, sizeof(default_urdf), "%s/sim_bridge/model/hyq.urdf", root);

    options_t o = {
        .hal_spec = "ode", .out_dir = "out", .urdf = default_urdf,
        .mode = CTRL_MODE_TRIAL, .stance = CTRL_STANCE_PSE,
        .duration_s = 180.0, .speed = 0.0,
        .train_s = cfg.schedule.train_ticks / HYQ_TICK_HZ,
        .closing_s = cfg.schedule.closing_ticks / HYQ_TICK_HZ,
        .test_s = cfg.schedule.test_ticks / HYQ_TICK_HZ,
        .delay_at_s = cfg.delay_start_tick / HYQ_TICK_HZ,
        .delay_for_s = cfg.delay_len_ticks / HYQ_TICK_HZ,
        .delay_ticks = cfg.delay_ticks,
        .freq_hz = cfg.trot.freq_hz,
        .grf_noise = world.grf_noise_std, .alpha = cfg.elm.alpha, .trunk_mass = cfg.trunk.mass, .physics_dt = world.physics_dt,
        .seed = world.seed, .hidden = (uint64_t)cfg.elm.hidden, .taps = (uint64_t)cfg.elm.taps,
        .net_seed = cfg.elm.seed, .input_mode = (int)cfg.elm.input_mode,
    };
    const cli_option_t opts[] = {
        { "hal", CLI_STRING, &o.hal_spec, 0, 0, NULL, "HAL backend NAME[:ARGS] (default ode)", NULL },
        { "mode", CLI_CHOICE, &o.mode, 0, 0, "target|trial", "target: reference controller only; trial: the paper's trial (default)", NULL },
        { "stance", CLI_CHOICE, &o.stance, 0, 0, "pse|rse", "stance estimator for the trunk controller (default pse)", NULL },
        { "duration", CLI_DOUBLE, &o.duration_s, HYQ_TICK_S, 1e6, NULL, "trial length [s] (default: train+closing+test, 180 in target mode)", &o.seen_duration },
        { "seed", CLI_UINT, &o.seed, 0, 9007199254740991.0, NULL, "seed of the sensor noise and initial perturbation (default 1)", NULL },
        { "speed", CLI_DOUBLE, &o.speed, 0.0, 1.0, NULL, "treadmill and trot forward speed [m/s] (default 0: in place)", NULL },
        { "out", CLI_STRING, &o.out_dir, 0, 0, NULL, "output directory (default out)", NULL },
        { "quiet", CLI_FLAG, &o.quiet, 0, 0, NULL, "no progress bar, no report", NULL },
        { "no-plots", CLI_FLAG, &o.no_plots, 0, 0, NULL, "do not draw the figures", NULL },
        { "train", CLI_DOUBLE, &o.train_s, 0.0, 1e5, NULL, "training phase [s] (default 120)", NULL },
        { "closing", CLI_DOUBLE, &o.closing_s, 0.0, 1e5, NULL, "closing phase [s] (default 30)", NULL },
        { "test", CLI_DOUBLE, &o.test_s, 0.0, 1e5, NULL, "testing phase [s] (default 30)", NULL },
        { "delay-at", CLI_DOUBLE, &o.delay_at_s, 0.0, 1e6, NULL, "disturbance start [s] (default 159)", NULL },
        { "delay-ticks", CLI_UINT, &o.delay_ticks, 0, DELAY_MAX_TICKS - 1, NULL, "disturbance delay [control ticks], 0 = off (default 10)", NULL },
        { "delay-for", CLI_DOUBLE, &o.delay_for_s, 0.0, 1e6, NULL, "disturbance duration [s] (default 1)", NULL },
        { "freq", CLI_DOUBLE, &o.freq_hz, 0.5, 3.0, NULL, "trot frequency [Hz] (default 1.6)", NULL },
        { "hidden", CLI_UINT, &o.hidden, 1, ELM_MAX_HIDDEN, NULL, "hidden neurons N (default 80)", NULL },
        { "taps", CLI_UINT, &o.taps, 1, ELM_MAX_TAPS, NULL, "time-buffer length M (default 80)", NULL },
        { "alpha", CLI_DOUBLE, &o.alpha, 1e-9, 1e9, NULL, "RLS regulariser, P0 = I/alpha", NULL },
        { "input-mode", CLI_CHOICE, &o.input_mode, 0, 0, "grf|grf-binary", "network inputs (default grf)", NULL },
        { "net-seed", CLI_UINT, &o.net_seed, 0, 4294967295.0, NULL, "seed of the network's random weights (same for every trial)", NULL },
        { "trunk-mass", CLI_DOUBLE, &o.trunk_mass, 1.0, 500.0, NULL, "mass the trunk controller compensates [kg] (default: the URDF's total)", NULL },
        { "grf-noise", CLI_DOUBLE, &o.grf_noise, 0.0, 1000.0, NULL, "load-cell noise std [N] (default 5)", NULL },
        { "physics-dt", CLI_DOUBLE, &o.physics_dt, 1e-4, HYQ_TICK_S, NULL, "physics step [s], must divide the control tick (default 0.001)", NULL },
        { "fault", CLI_LIST, &o.faults, 0, 0, NULL, "inject a fault KIND:ARGS, repeatable (docs/faults.md)", NULL },
        { "urdf", CLI_STRING, &o.urdf, 0, 0, NULL, "robot model (default sim_bridge/model/hyq.urdf)", NULL },
        { "lcm-url", CLI_STRING, &o.lcm_url, 0, 0, NULL, "also publish the trial log's events live on LCM, e.g. udpm://239.255.76.67:7667?ttl=0 (default off)", NULL },
    };
    const size_t nopts = sizeof(opts) / sizeof(opts[0]);
    char err[512];
    int rc = cli_parse(argc, argv, opts, nopts, err, sizeof(err));
    if (rc == 1) {
        cli_usage(stdout, "hyq_ctrl",
                  "Runs the HyQ reflex-network controller for one trial and writes summary.json,\n"
                  "trial.lcmlog and figures into --out.  HAL backends:", opts, nopts);
        char list[1024];
        hal_list(list, sizeof(list));
        printf("\nHAL backends:\n%s", list);
        return 0;
    }
    if (rc < 0) {
        fprintf(stderr, "hyq_ctrl: %s\n", err);
        return 2;
    }
    double substeps_f = (1.0 / HYQ_TICK_HZ) / o.physics_dt;
    int substeps = (int)lround(substeps_f);
    if (fabs(substeps_f - substeps) > 1e-6) {
        fprintf(stderr, "hyq_ctrl: --physics-dt: %g does not divide the %g s control tick\n", o.physics_dt, HYQ_TICK_S);
        return 2;
    }
    if (!o.seen_duration)
        o.duration_s = o.mode == CTRL_MODE_TRIAL ? o.train_s + o.closing_s + o.test_s
                                                 : HYQ_TRAIN_S + HYQ_CLOSING_S + HYQ_TEST_S;
    if (o.mode == CTRL_MODE_TRIAL && o.duration_s <= 0.0) {
        fprintf(stderr, "hyq_ctrl: --train + --closing + --test is 0: nothing to run\n");
        return 2;
    }

    cfg.mode = (ctrl_mode_t)o.mode;
    cfg.stance = (ctrl_stance_t)o.stance;
    cfg.schedule.train_ticks = (uint32_t)lround(o.train_s * HYQ_TICK_HZ);
    cfg.schedule.closing_ticks = (uint32_t)lround(o.closing_s * HYQ_TICK_HZ);
    cfg.schedule.test_ticks = (uint32_t)lround(o.test_s * HYQ_TICK_HZ);
    cfg.delay_start_tick = (uint32_t)lround(o.delay_at_s * HYQ_TICK_HZ);
    cfg.delay_len_ticks = (uint32_t)lround(o.delay_for_s * HYQ_TICK_HZ);
    cfg.delay_ticks = (uint32_t)o.delay_ticks;
    cfg.trot.freq_hz = (float)o.freq_hz;
    cfg.trunk.mass = (float)o.trunk_mass;
    cfg.trot.speed = (float)o.speed;
    cfg.elm.hidden = (int)o.hidden;
    cfg.elm.taps = (int)o.taps;
    cfg.elm.alpha = (float)o.alpha;
    cfg.elm.seed = (uint32_t)o.net_seed;
    cfg.elm.input_mode = (elm_input_mode_t)o.input_mode;
    world.seed = o.seed;
    world.treadmill_speed = o.speed;
    world.grf_noise_std = o.grf_noise;
    world.physics_dt = o.physics_dt;
    world.substeps = substeps;
    world.urdf_path = o.urdf;

    static hyq_ctrl_t ctrl; /* large (the network's P matrix); static storage, not the stack */
    rc = hyq_ctrl_init(&ctrl, &cfg);
    if (rc != 0) {
        fprintf(stderr, "hyq_ctrl: inconsistent controller configuration (%s)\n", strerror(-rc));
        return 2;
    }
    hal_fault_spec_t faults[HAL_FAULT_MAX];
    for (int i = 0; i < o.faults.n; i++) {
        if (hal_fault_parse(o.faults.items[i], &faults[i], err, sizeof(err)) != 0) {
            fprintf(stderr, "hyq_ctrl: %s\n", err);
            return 2;
        }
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
    if (o.faults.n > 0) {
        hal_t inner = hal;
        if (hal_fault_wrap(&hal, &inner, faults, o.faults.n, o.seed, 1.0 / HYQ_TICK_HZ) != 0) {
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
    write_options_json(&j, &o);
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

    signal(SIGINT, on_signal);
    signal(SIGTERM, on_signal);

    const double dt = 1.0 / HYQ_TICK_HZ;
    const uint64_t total_ticks = (uint64_t)llround(o.duration_s * HYQ_TICK_HZ);
    const double t_test0 = (cfg.schedule.train_ticks + cfg.schedule.closing_ticks) * dt;
    const double t_end = total_ticks * dt;
    trial_metrics_t m;
    if (o.mode == CTRL_MODE_TRIAL)
        metrics_init(&m, dt, o.freq_hz, t_test0, t_end, t_test0, t_end);
    else /* the reference trot: measure after the start-up ramp */
        metrics_init(&m, dt, o.freq_hz, cfg.trot.ramp_s + 1.0, t_end, 0.0, 0.0);

    progress_t prog;
    progress_init(&prog, o.quiet);
    hyq_sensors_t sensors;
    hyq_command_t cmd;
    hyq_tick_t rec;
    uint64_t tick = 0;
    int hal_error = 0;
    double step_sum_us = 0.0, step_max_us = 0.0;
    uint64_t overruns = 0;
    for (; tick < total_ticks && !g_stop_signal; tick++) {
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
        if (hal.ops->ground_truth)
            hal.ops->ground_truth(&hal, pos, rpy);
        const double t = tick * dt;

        memset(&rec, 0, sizeof(rec));
        rec.tick = (int64_t)tick;
        rec.t = t;
        rec.phase = (int8_t)tel->phase;
        rec.trained = (int8_t)tel->trained;
        rec.net_drives = (int8_t)tel->net_drives;
        rec.delay_active = (int8_t)tel->delay_active;
        rec.safe_mode = (int8_t)tel->safe_mode;
        rec.fault = tel->fault;
        memcpy(rec.q, sensors.q, sizeof(rec.q));
        memcpy(rec.qd, sensors.qd, sizeof(rec.qd));
        memcpy(rec.q_des, tel->q_des, sizeof(rec.q_des));
        memcpy(rec.qd_des, tel->qd_des, sizeof(rec.qd_des));
        memcpy(rec.q_target, tel->q_target, sizeof(rec.q_target));
        memcpy(rec.qd_target, tel->qd_target, sizeof(rec.qd_target));
        memcpy(rec.y_pred, tel->y_pred, sizeof(rec.y_pred));
        memcpy(rec.tau, tel->tau, sizeof(rec.tau));
        memcpy(rec.tau_s, tel->tau_s, sizeof(rec.tau_s));
        memcpy(rec.grf, sensors.grf, sizeof(rec.grf));
        for (int i = 0; i < HYQ_NUM_LEGS; i++) {
            rec.stance[i] = (int8_t)tel->stance[i];
            rec.stance_pse[i] = (int8_t)tel->stance_pse[i];
            rec.stance_rse[i] = (int8_t)tel->stance_rse[i];
        }
        for (int k = 0; k < 3; k++) {
            rec.trunk_pos[k] = (float)pos[k];
            rec.trunk_rpy[k] = (float)rpy[k];
        }
        rec.nrmse = tel->nrmse;
        rec.nrmse_avg = tel->nrmse_avg;
        trial_log_tick(log, (int64_t)llround(t * 1e6), &rec);
        if (tele)
            lcm_telemetry_tick(tele, &rec);

        const int net_ran = o.mode == CTRL_MODE_TRIAL && tick >= cfg.schedule.warmup_ticks;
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
            const char *ph = o.mode == CTRL_MODE_TRIAL && tel->phase < 3 ? TRIAL_PHASE_NAMES[tel->phase] : "target";
            snprintf(label, sizeof(label), "t=%6.1f s  %-7s", t, ph);
            progress_update(&prog, (double)tick / (double)total_ticks, label);
        }
    }
    progress_end(&prog);
    const double wall = wall_seconds() - prog.start_wall;
    const double sim_s = tick * dt;

    json_init(&j, json, sizeof(json));
    json_begin_object(&j, NULL);
    json_string(&j, "hal", o.hal_spec);
    json_string(&j, "mode", o.mode == CTRL_MODE_TRIAL ? "trial" : "target");
    json_string(&j, "stance", o.stance == CTRL_STANCE_RSE ? "rse" : "pse");
    json_int(&j, "seed", (long long)o.seed);
    json_number(&j, "speed_m_s", o.speed);
    json_number(&j, "duration_s", o.duration_s);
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
    json_bool(&j, "interrupted", g_stop_signal != 0);
    if (hal_error)
        json_string(&j, "hal_error", strerror(-hal_error));
    summary_controller_faults(&j, &ctrl.safety, dt);
    hal_health_t hh;
    if (hal.ops->health && hal.ops->health(&hal, &hh) == 0)
        summary_hal_health(&j, &hh, dt);
    if (o.faults.n > 0) {
        hal_fault_counts_t fc;
        hal_fault_counts(&hal, &fc);
        summary_injected(&j, &fc, &o.faults);
    }
    summary_phases(&j, o.mode == CTRL_MODE_TRIAL ? &cfg.schedule : NULL, dt);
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
    json_number(&j, "target_freq_hz", o.freq_hz);
    json_number(&j, "test_freq_hz", metrics_freq_hz(&m));
    json_number(&j, "freq_window_start_s", m.freq_t0);
    json_number(&j, "phase_drift_rad", metrics_phase_drift_rad(&m));
    json_number(&j, "swing_fraction", metrics_swing_fraction(&m));
    /* Trotting: the feet really leave the ground (a trot of duty D leaves each
     * foot unloaded ~(1 - D) of the time) at the commanded frequency. */
    const double f_meas = metrics_freq_hz(&m), swing = metrics_swing_fraction(&m);
    json_bool(&j, "trotting", !m.fell && isfinite(f_meas) && fabs(f_meas - o.freq_hz) < 0.05 * o.freq_hz &&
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
                o.mode == CTRL_MODE_TRIAL ? "trial" : "target trot", o.stance == CTRL_STANCE_RSE ? "RSE" : "PSE",
                sim_s, wall, wall > 0 ? sim_s / wall : 0.0,
                m.fell ? "FELL" : "did not fall", o.out_dir);
    if (!o.no_plots && !g_stop_signal) {
        char plot_cmd[3 * PATH_MAX];
        snprintf(plot_cmd, sizeof(plot_cmd), "'%s/.venv/bin/python' -m hyqtools.plot_trial '%s'%s", root,
                 o.out_dir, o.quiet ? " >/dev/null" : "");
        if (system(plot_cmd) != 0)
            fprintf(stderr, "hyq_ctrl: the figures could not be drawn (run: .venv/bin/python -m hyqtools.plot_trial %s)\n", o.out_dir);
    }
    if (hal_error) {
        fprintf(stderr, "hyq_ctrl: HAL error: %s\n", strerror(-hal_error));
        return 1;
    }
    return 0;
}
