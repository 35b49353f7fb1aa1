/* options.c - hyq_ctrl's option table and what it turns into (see options.h). */
#include "options.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "hal.h"
#include "hyq_timing.h"
#include "net_cli.h"
#include "program.h"
#include "world_cli.h"

/* The defaults: the firmware's configuration and the trial's world, in the
 * command line's units. */
static void set_defaults(ctrl_options_t *o)
{
    memset(o, 0, sizeof(*o));
    hyq_ctrl_config_default(&o->cfg);
    world_options_default(&o->world);
    program_path(o->urdf, sizeof(o->urdf), "sim_bridge/model/hyq.urdf");
    o->world.urdf_path = o->urdf;
    o->hal_spec = "ode";
    o->out_dir = "out";
    const hyq_ctrl_config_t *c = &o->cfg;
    o->cl.mode = (int)c->mode;
    o->cl.stance = (int)c->stance;
    o->cl.train_s = c->schedule.train_ticks / (double)HYQ_TICK_HZ;
    o->cl.closing_s = c->schedule.closing_ticks / (double)HYQ_TICK_HZ;
    o->cl.test_s = c->schedule.test_ticks / (double)HYQ_TICK_HZ;
    o->cl.delay_at_s = c->delay_start_tick / (double)HYQ_TICK_HZ;
    o->cl.delay_for_s = c->delay_len_ticks / (double)HYQ_TICK_HZ;
    o->cl.delay_ticks = c->delay_ticks;
    o->cl.freq_hz = c->trot.freq_hz;
    o->cl.hidden = (uint64_t)c->elm.hidden;
    o->cl.taps = (uint64_t)c->elm.taps;
    o->cl.alpha = c->elm.alpha;
    o->cl.net_seed = c->elm.seed;
    o->cl.input_mode = (int)c->elm.input_mode;
    o->cl.trunk_mass = c->trunk.mass;
    o->cl.trunk_ki = c->trunk.ki_rpy[0];
    o->cl.trunk_com = "0,0,0";
    o->cl.latency_ms = c->link.latency_s * 1e3;
    o->cl.jitter_ms = c->link.jitter_s * 1e3;
    o->cl.grf_source = (int)c->grf_source;
    o->cl.trunk_state = (int)c->trunk_state;
    /* the sensor models' magnitudes when a factor is switched on */
    o->world.torque_noise_std = WORLD_TORQUE_NOISE_ON;
    o->cl.imu_noise = WORLD_IMU_ATT_NOISE_ON;
    o->cl.imu_bias = WORLD_IMU_ATT_BIAS_ON;
    o->cl.gyro_noise = WORLD_IMU_RATE_NOISE_ON;
    o->cl.gyro_bias = WORLD_IMU_RATE_BIAS_ON;
    o->duration_s = o->cl.train_s + o->cl.closing_s + o->cl.test_s;
}

/* The table, in the order of the options record (the trial log's HYQ_TRIAL
 * event); the rows marked summary also head summary.json.  The realism
 * factors' rows, from --latency to --test-hook-nan-clock, are echoed as one
 * object (ctrl_options_realism_json). */
static size_t build_table(ctrl_options_t *o, cli_option_t *t)
{
    const cli_option_t rows[] = {
        { "hal", CLI_STRING, &o->hal_spec, 0, 0, NULL, "HAL backend NAME[:ARGS], listed below", NULL, "hal", 1, NULL },
        { "mode", CLI_CHOICE, &o->cl.mode, 0, 0, "target|trial",
          "target: the reference controller only; trial: the paper's trial", NULL, "mode", 1, NULL },
        { "stance", CLI_CHOICE, &o->cl.stance, 0, 0, "pse|rse", "stance estimator for the trunk controller", NULL,
          "stance", 1, NULL },
        WORLD_OPT_SEED(&o->world),
        WORLD_OPT_SPEED(&o->world),
        { "duration", CLI_DOUBLE, &o->duration_s, HYQ_TICK_S, 1e6, NULL,
          "trial length [s]; in trial mode train + closing + test unless given", &o->cl.seen_duration, "duration_s",
          1, NULL },
        { "train", CLI_DOUBLE, &o->cl.train_s, 0.0, 1e5, NULL, "training phase [s]", NULL, "train_s", 0, NULL },
        { "closing", CLI_DOUBLE, &o->cl.closing_s, 0.0, 1e5, NULL, "closing phase [s]", NULL, "closing_s", 0, NULL },
        { "test", CLI_DOUBLE, &o->cl.test_s, 0.0, 1e5, NULL, "testing phase [s]", NULL, "test_s", 0, NULL },
        { "delay-at", CLI_DOUBLE, &o->cl.delay_at_s, 0.0, 1e6, NULL, "disturbance start [s]", NULL, "delay_at_s", 0,
          NULL },
        { "delay-ticks", CLI_UINT, &o->cl.delay_ticks, 0, DELAY_MAX_TICKS - 1, NULL,
          "disturbance delay [control ticks], 0 = off", NULL, "delay_ticks", 0, NULL },
        { "delay-for", CLI_DOUBLE, &o->cl.delay_for_s, 0.0, 1e6, NULL, "disturbance duration [s]", NULL,
          "delay_for_s", 0, NULL },
        { "freq", CLI_DOUBLE, &o->cl.freq_hz, 0.5, 3.0, NULL, "trot frequency [Hz]", NULL, "freq_hz", 0, NULL },
        NET_OPT_HIDDEN(&o->cl.hidden),
        NET_OPT_TAPS(&o->cl.taps),
        NET_OPT_ALPHA(&o->cl.alpha),
        NET_OPT_INPUT_MODE(&o->cl.input_mode),
        { "net-seed", CLI_UINT, &o->cl.net_seed, 0, 4294967295.0, NULL,
          "seed of the network's random input weights", &o->cl.seen_net_seed, "net_seed", 0,
          "--seed (its low 32 bits)" },
        WORLD_OPT_GRF_NOISE(&o->world),
        WORLD_OPT_SPREAD(&o->world),
        { "trunk-mass", CLI_DOUBLE, &o->cl.trunk_mass, 1.0, 500.0, NULL,
          "mass the trunk controller compensates [kg]", NULL, "trunk_mass_kg", 0, "the URDF's total mass" },
        WORLD_OPT_PHYSICS_DT(&o->world),
        WORLD_OPT_QUICKSTEP_ITERS(&o->world),
        WORLD_OPT_SOLVER(&o->world),
        { "trunk-ki", CLI_DOUBLE, &o->cl.trunk_ki, 0.0, 1e5, NULL,
          "integral gain of the trunk's roll/pitch [N m/(rad s)]; 0: the RCF's PD only", NULL, "trunk_ki", 0, NULL },
        { "trunk-com", CLI_STRING, &o->cl.trunk_com, 0, 0, NULL,
          "CoM the trunk controller assumes, X,Y,Z in the trunk frame [m]", NULL, "trunk_com", 0, NULL },
        /* the realism factors: the "realism" object */
        { "latency", CLI_DOUBLE, &o->cl.latency_ms, 0.0, 100.0, NULL,
          "realism: mean network-to-motor latency [ms], 0 = off", NULL, "latency_ms", 0, NULL },
        { "latency-jitter", CLI_DOUBLE, &o->cl.jitter_ms, 0.0, 100.0, NULL,
          "realism: uniform +- spread of that latency [ms]", NULL, "latency_jitter_ms", 0, NULL },
        { "grf-source", CLI_CHOICE, &o->cl.grf_source, 0, 0, "loadcells|torques",
          "realism: network GRF from the load cells or -(J^T)^-1 tau of the torque sensors", NULL, "grf_source", 0,
          NULL },
        WORLD_OPT_TORQUE_NOISE(&o->world),
        { "trunk-state", CLI_CHOICE, &o->cl.trunk_state, 0, 0, "truth|estimate",
          "realism: trunk height/attitude from the simulator or IMU + leg odometry", NULL, "trunk_state", 0, NULL },
        WORLD_OPT_IMU_NOISE(&o->cl.imu_noise),
        WORLD_OPT_IMU_BIAS(&o->cl.imu_bias),
        WORLD_OPT_GYRO_NOISE(&o->cl.gyro_noise),
        WORLD_OPT_GYRO_BIAS(&o->cl.gyro_bias),
        { "test-hook-nan-clock", CLI_FLAG, &o->cl.hook_nan_clock, 0, 0, NULL,
          "test hook: every trot-generator output is NaN from the test phase on (tests only)", NULL,
          "test_hook_nan_clock", 0, NULL },
        /* not part of the trial's record */
        { "out", CLI_STRING, &o->out_dir, 0, 0, NULL, "output directory", NULL, NULL, 0, NULL },
        { "quiet", CLI_FLAG, &o->quiet, 0, 0, NULL, "no progress bar, no report", NULL, NULL, 0, NULL },
        { "no-plots", CLI_FLAG, &o->no_plots, 0, 0, NULL, "do not draw the figures", NULL, NULL, 0, NULL },
        { "fault", CLI_LIST, &o->fault_args, 0, 0, NULL, "inject a fault KIND:ARGS, repeatable (docs/faults.md)",
          NULL, NULL, 0, NULL },
        WORLD_OPT_URDF(&o->world),
        { "lcm-url", CLI_STRING, &o->lcm_url, 0, 0, NULL,
          "also publish the trial log's events live on LCM, e.g. udpm://239.255.76.67:7667?ttl=0", NULL, NULL, 0,
          "off" },
        { "realtime", CLI_FLAG, &o->realtime, 0, 0, NULL,
          "pace the ticks at the control rate of the wall clock, whatever the backend (the trial is the same)", NULL,
          "realtime", 0, NULL },
        { "bus-auth", CLI_STRING, &o->world.bus_auth_keyfile, 0, 0, NULL,
          "authenticate every bus frame (CAN FD, AES-CMAC) with the 128-bit key in KEYFILE; ./hyq_sim needs the same",
          NULL, NULL, 0, "off" },
        { "rerun", CLI_STRING, &o->rerun_addr, 0, 0, NULL,
          "also stream the trial live to the Rerun viewer at HOST:PORT, e.g. 127.0.0.1:9876 (docs/tools.md)", NULL,
          NULL, 0, "off" },
    };
    const size_t n = sizeof(rows) / sizeof(rows[0]);
    _Static_assert(sizeof(rows) / sizeof(rows[0]) <= CTRL_MAX_OPTIONS, "CTRL_MAX_OPTIONS too small");
    memcpy(t, rows, sizeof(rows));
    for (size_t i = 0; i < n; i++) {
        if (!strcmp(rows[i].name, "latency"))
            o->realism_first = i;
        if (!strcmp(rows[i].name, "test-hook-nan-clock"))
            o->realism_end = i + 1;
    }
    return n;
}

static void usage(const ctrl_options_t *o)
{
    cli_usage(stdout, "hyq_ctrl",
              "Runs the HyQ reflex-network controller for one trial and writes summary.json,\n"
              "trial.lcmlog and figures into --out.",
              o->table, o->n_table);
    char list[1024];
    hal_list(list, sizeof(list));
    printf("\nHAL backends:\n%s", list);
}

/* --trunk-com=X,Y,Z: three finite numbers [m]; 0 or -1 with a message. */
static int parse_com(const char *text, float com[3], char *err, size_t errlen)
{
    double v[3];
    char tail;
    if (sscanf(text, "%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &tail) != 3 || !isfinite(v[0] + v[1] + v[2]) ||
        fabs(v[0]) > 0.5 || fabs(v[1]) > 0.5 || fabs(v[2]) > 0.5) {
        snprintf(err, errlen, "--trunk-com: '%.40s' is not X,Y,Z in metres (each within +-0.5)", text);
        return -1;
    }
    for (int k = 0; k < 3; k++)
        com[k] = (float)v[k];
    return 0;
}

/* The realism factors into the controller's configuration and the world. */
static void finish_realism(ctrl_options_t *o)
{
    hyq_ctrl_config_t *c = &o->cfg;
    c->link.latency_s = (float)(o->cl.latency_ms * 1e-3);
    c->link.jitter_s = (float)(o->cl.jitter_ms * 1e-3);
    c->link.seed = (uint32_t)o->world.seed ^ 0x6c696e6bu; /* the trial's seed, its own stream ("link") */
    c->grf_source = (ctrl_grf_source_t)o->cl.grf_source;
    c->trunk_state = (ctrl_trunk_state_t)o->cl.trunk_state;
    if (o->cl.hook_nan_clock)
        c->test_nan_clock_from_tick = c->schedule.train_ticks + c->schedule.closing_ticks;
    if (o->cl.trunk_state) {
        o->world.imu_att_noise_std = o->cl.imu_noise;
        o->world.imu_att_bias_std = o->cl.imu_bias;
        o->world.imu_rate_noise_std = o->cl.gyro_noise;
        o->world.imu_rate_bias_std = o->cl.gyro_bias;
    }
}

/* The command line's values into the controller's configuration: seconds to
 * ticks, here and only here.  0, or -1 with a message. */
static int finish(ctrl_options_t *o, char *err, size_t errlen)
{
    if (world_cli_finish(&o->world, err, errlen) != 0)
        return -1;
    if (!o->cl.seen_duration && o->cl.mode == CTRL_MODE_TRIAL)
        o->duration_s = o->cl.train_s + o->cl.closing_s + o->cl.test_s;
    if (o->cl.mode == CTRL_MODE_TRIAL && o->duration_s <= 0.0) {
        snprintf(err, errlen, "--train + --closing + --test is 0: nothing to run");
        return -1;
    }
    hyq_ctrl_config_t *c = &o->cfg;
    c->mode = (ctrl_mode_t)o->cl.mode;
    c->stance = (ctrl_stance_t)o->cl.stance;
    c->schedule.train_ticks = (uint32_t)lround(o->cl.train_s * HYQ_TICK_HZ);
    c->schedule.closing_ticks = (uint32_t)lround(o->cl.closing_s * HYQ_TICK_HZ);
    c->schedule.test_ticks = (uint32_t)lround(o->cl.test_s * HYQ_TICK_HZ);
    c->delay_start_tick = (uint32_t)lround(o->cl.delay_at_s * HYQ_TICK_HZ);
    c->delay_len_ticks = (uint32_t)lround(o->cl.delay_for_s * HYQ_TICK_HZ);
    c->delay_ticks = (uint32_t)o->cl.delay_ticks;
    c->trot.freq_hz = (float)o->cl.freq_hz;
    c->trot.speed = (float)o->world.treadmill_speed; /* trot against the belt */
    c->trunk.mass = (float)o->cl.trunk_mass;
    c->trunk.ki_rpy[0] = c->trunk.ki_rpy[1] = (float)o->cl.trunk_ki;
    if (parse_com(o->cl.trunk_com, c->trunk.com_offset, err, errlen) != 0)
        return -1;
    finish_realism(o);
    c->elm.hidden = (int)o->cl.hidden;
    c->elm.taps = (int)o->cl.taps;
    c->elm.alpha = (float)o->cl.alpha;
    if (!o->cl.seen_net_seed) /* each trial its own network, unless pinned */
        o->cl.net_seed = (uint32_t)o->world.seed;
    c->elm.seed = (uint32_t)o->cl.net_seed;
    c->elm.input_mode = (elm_input_mode_t)o->cl.input_mode;
    for (int i = 0; i < o->fault_args.n; i++)
        if (hal_fault_parse(o->fault_args.items[i], &o->faults[i], err, errlen) != 0)
            return -1;
    o->n_faults = o->fault_args.n;
    return 0;
}

int ctrl_options_parse(ctrl_options_t *o, int argc, char **argv)
{
    set_defaults(o);
    o->n_table = build_table(o, o->table);
    char err[512];
    const int rc = cli_parse(argc, argv, o->table, o->n_table, err, sizeof(err));
    if (rc == 1) {
        usage(o);
        return 1;
    }
    if (rc < 0 || finish(o, err, sizeof(err)) != 0) {
        fprintf(stderr, "hyq_ctrl: %s\n", err);
        return 2;
    }
    return 0;
}

void ctrl_options_json(json_out_t *j, const ctrl_options_t *o, int summary_only)
{
    cli_echo_json(j, o->table, o->realism_first, summary_only);
    if (!summary_only)
        ctrl_options_realism_json(j, o);
    cli_echo_json(j, o->table + o->realism_end, o->n_table - o->realism_end, summary_only);
    if (summary_only)
        return;
    json_bool(j, "bus_auth", o->world.bus_auth_keyfile != NULL); /* the key file's name at most, never the key */
    if (o->world.bus_auth_keyfile)
        json_string(j, "bus_auth_keyfile", o->world.bus_auth_keyfile);
}

void ctrl_options_realism_json(json_out_t *j, const ctrl_options_t *o)
{
    json_begin_object(j, "realism");
    cli_echo_json(j, o->table + o->realism_first, o->realism_end - o->realism_first, 0);
    json_end_object(j);
}
