/* options.c - hyq_ctrl's option table and what it turns into (see options.h). */
#include "options.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hal.h"
#include "hyq_timing.h"
#include "net_cli.h"
#include "program.h"
#include "stall_list.h"
#include "world_cli.h"

/* The defaults: the firmware's configuration and the trial's world, with the
 * sensor models' magnitudes for when a realism factor switches them on. */
static void set_defaults(ctrl_options_t *o)
{
    memset(o, 0, sizeof(*o));
    hyq_ctrl_config_default(&o->cfg);
    world_options_default(&o->world);
    program_path(o->urdf, sizeof(o->urdf), "sim_bridge/model/hyq.urdf");
    o->world.urdf_path = o->urdf;
    o->world.torque_noise_std = WORLD_TORQUE_NOISE_ON;
    o->world.imu_att_noise_std = WORLD_IMU_ATT_NOISE_ON;
    o->world.imu_att_bias_std = WORLD_IMU_ATT_BIAS_ON;
    o->world.imu_rate_noise_std = WORLD_IMU_RATE_NOISE_ON;
    o->world.imu_rate_bias_std = WORLD_IMU_RATE_BIAS_ON;
    o->hal_spec = "ode";
    o->out_dir = "out";
    const trial_schedule_t *s = &o->cfg.schedule;
    o->duration_s = (s->train_ticks + s->closing_ticks + s->test_ticks) / (double)HYQ_TICK_HZ;
}

/* The table, in the order of the options record (the trial log's HYQ_TRIAL
 * event); the rows marked CLI_ECHO_SUMMARY also head summary.json, and the
 * realism factors' rows are the "realism" object of both. */
static size_t build_table(ctrl_options_t *o, cli_option_t *t)
{
    hyq_ctrl_config_t *c = &o->cfg;
    const char *const realism = CTRL_GROUP_REALISM;
    const cli_option_t rows[] = {
        { .name = "hal", .kind = CLI_STRING, .field = CLI_STR(&o->hal_spec),
          .help = "HAL backend NAME[:ARGS], listed below", .echo = CLI_ECHO_SUMMARY, .json = "hal" },
        { .name = "mode", .kind = CLI_CHOICE, .field = CLI_INT(&c->mode), .choices = "target|trial",
          .help = "target: the reference controller only; trial: the paper's trial", .echo = CLI_ECHO_SUMMARY,
          .json = "mode" },
        { .name = "stance", .kind = CLI_CHOICE, .field = CLI_INT(&c->stance), .choices = "pse|rse",
          .help = "stance estimator for the trunk controller", .echo = CLI_ECHO_SUMMARY, .json = "stance" },
        WORLD_OPT_SEED(&o->world),
        WORLD_OPT_SPEED(&o->world),
        { .name = "duration", .kind = CLI_REAL, .field = CLI_F64(&o->duration_s), .min = HYQ_TICK_S, .max = 1e6,
          .help = "trial length [s]; in trial mode train + closing + test unless given", .echo = CLI_ECHO_SUMMARY,
          .json = "duration_s", .seen = &o->seen_duration },
        { .name = "train", .kind = CLI_REAL, .field = CLI_INT(&c->schedule.train_ticks), .scale = HYQ_TICK_HZ,
          .min = 0.0, .max = 1e5, .help = "training phase [s]", .echo = CLI_ECHO_RECORD, .json = "train_s" },
        { .name = "closing", .kind = CLI_REAL, .field = CLI_INT(&c->schedule.closing_ticks), .scale = HYQ_TICK_HZ,
          .min = 0.0, .max = 1e5, .help = "closing phase [s]", .echo = CLI_ECHO_RECORD, .json = "closing_s" },
        { .name = "test", .kind = CLI_REAL, .field = CLI_INT(&c->schedule.test_ticks), .scale = HYQ_TICK_HZ,
          .min = 0.0, .max = 1e5, .help = "testing phase [s]", .echo = CLI_ECHO_RECORD, .json = "test_s" },
        { .name = "delay-at", .kind = CLI_REAL, .field = CLI_INT(&c->delay_start_tick), .scale = HYQ_TICK_HZ,
          .min = 0.0, .max = 1e6, .help = "disturbance start [s]", .echo = CLI_ECHO_RECORD, .json = "delay_at_s",
          .acts_from = &c->delay_start_tick },
        { .name = "delay-ticks", .kind = CLI_COUNT, .field = CLI_INT(&c->delay_ticks), .min = 0,
          .max = DELAY_MAX_TICKS - 1, .help = "disturbance delay [control ticks], 0 = off", .echo = CLI_ECHO_RECORD,
          .json = "delay_ticks", .acts_from = &c->delay_start_tick },
        { .name = "delay-for", .kind = CLI_REAL, .field = CLI_INT(&c->delay_len_ticks), .scale = HYQ_TICK_HZ,
          .min = 0.0, .max = 1e6, .help = "disturbance duration [s]", .echo = CLI_ECHO_RECORD, .json = "delay_for_s",
          .acts_from = &c->delay_start_tick },
        { .name = "freq", .kind = CLI_REAL, .field = CLI_F32(&c->trot.freq_hz), .min = 0.5, .max = 3.0,
          .help = "trot frequency [Hz]", .echo = CLI_ECHO_RECORD, .json = "freq_hz" },
        NET_OPT_HIDDEN(&c->elm),
        NET_OPT_TAPS(&c->elm),
        NET_OPT_ALPHA(&c->elm),
        NET_OPT_INPUT_MODE(&c->elm),
        NET_OPT_SEED("net-seed", &c->elm, &o->seen_net_seed, "--seed (its low 32 bits)"),
        WORLD_OPT_GRF_NOISE(&o->world),
        WORLD_OPT_SPREAD(&o->world),
        { .name = "trunk-mass", .kind = CLI_REAL, .field = CLI_F32(&c->trunk.mass), .min = 1.0, .max = 500.0,
          .help = "mass the trunk controller compensates [kg]", .echo = CLI_ECHO_RECORD, .json = "trunk_mass_kg",
          .default_text = "the URDF's total mass" },
        WORLD_OPT_PHYSICS_DT(&o->world),
        WORLD_OPT_QUICKSTEP_ITERS(&o->world),
        WORLD_OPT_SOLVER(&o->world),
        WORLD_OPT_ACTUATOR(&o->world),
        /* roll and pitch: one gain for both */
        { .name = "trunk-ki", .kind = CLI_REAL, .field = CLI_F32N(c->trunk.ki_rpy, 2), .min = 0.0, .max = 1e5,
          .help = "integral gain of the trunk's roll/pitch [N m/(rad s)]; 0: the RCF's PD only",
          .echo = CLI_ECHO_RECORD, .json = "trunk_ki" },
        { .name = "trunk-com", .kind = CLI_VECTOR, .field = CLI_F32N(c->trunk.com_offset, 3), .min = -0.5,
          .max = 0.5, .help = "CoM the trunk controller assumes, X,Y,Z in the trunk frame [m]",
          .echo = CLI_ECHO_RECORD, .json = "trunk_com" },
        /* the realism factors */
        { .name = "latency", .kind = CLI_REAL, .field = CLI_F32(&c->link.latency_s), .scale = 1e-3, .min = 0.0,
          .max = 100.0, .help = "realism: mean network-to-motor latency [ms], 0 = off", .echo = CLI_ECHO_RECORD,
          .json = "latency_ms", .group = realism, .seen = &o->seen_latency },
        { .name = "latency-jitter", .kind = CLI_REAL, .field = CLI_F32(&c->link.jitter_s), .scale = 1e-3,
          .min = 0.0, .max = 100.0, .help = "realism: uniform +- spread of that latency [ms]",
          .echo = CLI_ECHO_RECORD, .json = "latency_jitter_ms", .group = realism, .seen = &o->seen_latency },
        /* the trace's file name and run are echoed from what finish_trace() read */
        { .name = "latency-trace", .kind = CLI_STRING, .field = CLI_STR(&o->latency_trace_path),
          .help = "realism: replay the network loop's lag and stalls from an origloop-trace v1 FILE, tick by tick "
                  "(instead of --latency)",
          .default_text = "off" },
        { .kind = CLI_STRING, .field = CLI_STR(&o->latency_trace_name), .echo = CLI_ECHO_RECORD,
          .json = "latency_trace", .group = realism },
        { .kind = CLI_STRING, .field = CLI_STR(&o->latency_trace_run), .echo = CLI_ECHO_RECORD,
          .json = "latency_trace_run", .group = realism },
        { .name = "latency-trace-offset", .kind = CLI_COUNT, .field = CLI_INT(&o->latency_trace_offset), .min = 0,
          .max = 4294967295.0, .help = "realism: the trace's row the trial starts at (it wraps around at the end)",
          .echo = CLI_ECHO_RECORD, .json = "latency_trace_offset", .group = realism, .seen = &o->seen_trace_offset,
          .default_text = "drawn from --seed" },
        { .name = "net-stall", .kind = CLI_STRING, .field = CLI_STR(&o->net_stall_spec),
          .help = "realism: the network process stalls from AT [s] for MS [ms]: it holds its output and skips "
                  "those ticks' samples; AT:MS[,AT:MS...]",
          .echo = CLI_ECHO_RECORD, .json = "net_stall", .group = realism, .default_text = "off",
          .acts_from = &o->net_stall_from },
        { .name = "grf-source", .kind = CLI_CHOICE, .field = CLI_INT(&c->grf_source), .choices = "loadcells|torques",
          .help = "realism: network GRF from the load cells or -(J^T)^-1 tau of the torque sensors",
          .echo = CLI_ECHO_RECORD, .json = "grf_source", .group = realism },
        WORLD_OPT_TORQUE_NOISE(&o->world, realism),
        { .name = "trunk-state", .kind = CLI_CHOICE, .field = CLI_INT(&c->trunk_state), .choices = "truth|estimate",
          .help = "realism: trunk height/attitude from the simulator or IMU + leg odometry",
          .echo = CLI_ECHO_RECORD, .json = "trunk_state", .group = realism },
        WORLD_OPT_IMU_NOISE(&o->world, realism),
        WORLD_OPT_IMU_BIAS(&o->world, realism),
        WORLD_OPT_GYRO_NOISE(&o->world, realism),
        WORLD_OPT_GYRO_BIAS(&o->world, realism),
        { .name = "test-hook-nan-clock", .kind = CLI_FLAG, .field = CLI_INT(&o->test_hook_nan_clock),
          .help = "test hook: every trot-generator output is NaN from the test phase on (tests only)",
          .echo = CLI_ECHO_RECORD, .json = "test_hook_nan_clock", .group = realism },
        /* the program's own */
        { .name = "out", .kind = CLI_STRING, .field = CLI_STR(&o->out_dir), .help = "output directory", .acts_from = &CLI_ACTS_NEVER },
        { .name = "quiet", .kind = CLI_FLAG, .field = CLI_INT(&o->quiet), .help = "no progress bar, no report", .acts_from = &CLI_ACTS_NEVER },
        { .name = "no-plots", .kind = CLI_FLAG, .field = CLI_INT(&o->no_plots), .help = "do not draw the figures", .acts_from = &CLI_ACTS_NEVER },
        { .name = "no-log", .kind = CLI_FLAG, .field = CLI_INT(&o->no_log),
          .help = "write no trial.lcmlog, summary.json only (the same summary; large sweeps); needs --no-plots",
          .acts_from = &CLI_ACTS_NEVER },
        { .name = "fault", .kind = CLI_LIST, .field = CLI_LST(&o->fault_args),
          .help = "inject a fault KIND:ARGS, repeatable (docs/faults.md)" },
        WORLD_OPT_URDF(&o->world),
        { .name = "lcm-url", .kind = CLI_STRING, .field = CLI_STR(&o->lcm_url),
          .help = "also publish the trial log's events live on LCM, e.g. udpm://239.255.76.67:7667?ttl=0",
          .default_text = "off", .acts_from = &CLI_ACTS_NEVER },
        { .name = "realtime", .kind = CLI_FLAG, .field = CLI_INT(&o->realtime),
          .help = "pace the ticks at the control rate of the wall clock, whatever the backend (the trial is the same)",
          .echo = CLI_ECHO_RECORD, .json = "realtime", .acts_from = &CLI_ACTS_NEVER },
        /* echoed as "bus_auth": true/false and the key file's name at most, never the key */
        { .name = "bus-auth", .kind = CLI_STRING, .field = CLI_STR(&o->bus_auth_keyfile),
          .help = "authenticate every bus frame (CAN FD, AES-CMAC) with the 128-bit key in KEYFILE (NAME.hex: 32 hex "
                  "digits, or NAME.bin: 16 bytes; chmod 600); ./hyq_sim needs the same",
          .echo = CLI_ECHO_RECORD, .json = "bus_auth_keyfile", .json_given = "bus_auth", .default_text = "off" },
        { .name = "rerun", .kind = CLI_STRING, .field = CLI_STR(&o->rerun_addr),
          .help = "also stream the trial live to the Rerun viewer at HOST:PORT, e.g. 127.0.0.1:9876 (docs/tools.md)",
          .default_text = "off", .acts_from = &CLI_ACTS_NEVER },
        /* checkpoints (docs/checkpoints.md, "The program") */
        { .name = "checkpoint-at", .kind = CLI_STRING, .field = CLI_STR(&o->checkpoint_at),
          .help = "write the trial's complete state at these simulated times S[,S...] [s] (DIR/tS.ckpt)",
          .default_text = "none", .acts_from = &CLI_ACTS_NEVER },
        { .name = "checkpoint-dir", .kind = CLI_STRING, .field = CLI_STR(&o->checkpoint_dir),
          .help = "where --checkpoint-at writes", .default_text = "--out", .acts_from = &CLI_ACTS_NEVER },
        { .name = "checkpoint-stop", .kind = CLI_FLAG, .field = CLI_INT(&o->checkpoint_stop),
          .help = "end the trial at its last --checkpoint-at (a prefix to --resume from)",
          .acts_from = &CLI_ACTS_NEVER },
        { .name = "resume", .kind = CLI_STRING, .field = CLI_STR(&o->resume_path),
          .help = "continue the trial of checkpoint FILE; the options given change only what acts after its time",
          .default_text = "off", .acts_from = &CLI_ACTS_NEVER },
    };
    _Static_assert(sizeof(rows) / sizeof(rows[0]) <= CTRL_MAX_OPTIONS, "CTRL_MAX_OPTIONS too small");
    memcpy(t, rows, sizeof(rows));
    return sizeof(rows) / sizeof(rows[0]);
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

/* --latency-trace: the file is read and checked before anything runs; it
 * replaces the latency model, and the trial starts at a row of its own. */
static int finish_trace(ctrl_options_t *o, char *err, size_t errlen)
{
    if (!o->latency_trace_path) {
        if (o->seen_trace_offset) {
            snprintf(err, errlen, "--latency-trace-offset needs --latency-trace");
            return -1;
        }
        return 0;
    }
    if (o->seen_latency) {
        snprintf(err, errlen, "--latency-trace replaces --latency and --latency-jitter: give one or the other");
        return -1;
    }
    if (latency_trace_load(&o->trace, o->latency_trace_path, err, errlen) != 0)
        return -1;
    if (!o->seen_trace_offset) {
        o->latency_trace_offset = latency_trace_offset(&o->trace, o->world.seed);
    } else if (o->latency_trace_offset >= o->trace.rows) {
        snprintf(err, errlen, "--latency-trace-offset: %u is beyond the trace's %u rows", o->latency_trace_offset,
                 o->trace.rows);
        return -1;
    }
    const char *slash = strrchr(o->latency_trace_path, '/');
    o->latency_trace_name = slash ? slash + 1 : o->latency_trace_path;
    o->latency_trace_run = o->trace.run[0] ? o->trace.run : NULL;
    o->cfg.link.per_tick = 1u;
    return 0;
}

/* --checkpoint-at's times as ticks, ascending.  0, or -1 with a message. */
static int finish_checkpoints(ctrl_options_t *o, char *err, size_t errlen)
{
    if ((o->checkpoint_at || o->resume_path) && o->n_faults > 0) {
        snprintf(err, errlen, "--fault cannot be checkpointed (the faults' streams are not carried): leave out "
                 "--checkpoint-at and --resume");
        return -1;
    }
    if ((o->checkpoint_dir || o->checkpoint_stop) && !o->checkpoint_at) {
        snprintf(err, errlen, "--checkpoint-dir and --checkpoint-stop need --checkpoint-at");
        return -1;
    }
    o->n_checkpoints = 0;
    const uint64_t total = (uint64_t)llround(o->duration_s * HYQ_TICK_HZ);
    for (const char *p = o->checkpoint_at; p && *p;) {
        char *end;
        const double s = strtod(p, &end);
        const uint64_t tick = (uint64_t)llround(s * HYQ_TICK_HZ);
        if (end == p || (*end && *end != ',') || !(s >= 0.0) || tick >= total) {
            snprintf(err, errlen, "--checkpoint-at=%s: expected times S[,S...] in [0, %g) s", o->checkpoint_at,
                     o->duration_s);
            return -1;
        }
        if (o->n_checkpoints == CTRL_MAX_CHECKPOINTS || (o->n_checkpoints > 0 &&
                                                         tick <= o->checkpoint_ticks[o->n_checkpoints - 1])) {
            snprintf(err, errlen, "--checkpoint-at=%s: at most %d times, ascending", o->checkpoint_at,
                     CTRL_MAX_CHECKPOINTS);
            return -1;
        }
        o->checkpoint_ticks[o->n_checkpoints++] = tick;
        p = *end ? end + 1 : end;
    }
    return 0;
}

/* The arguments that decide the trial (every row's but the program's own),
 * NUL-separated into o->trial_args.  0, or -1 with a message. */
static int keep_trial_args(ctrl_options_t *o, int argc, char **argv, char *err, size_t errlen)
{
    o->trial_args_len = o->n_trial_args = 0;
    for (int i = 1; i < argc; i++) {
        int value_follows;
        const cli_option_t *row = cli_row_of(o->table, o->n_table, argv[i], &value_follows);
        const int keep = row && row->acts_from != &CLI_ACTS_NEVER;
        for (int k = 0; k <= value_follows && i + k < argc; k++) {
            const size_t len = strlen(argv[i + k]) + 1;
            if (!keep)
                continue;
            if (o->trial_args_len + len > sizeof(o->trial_args)) {
                snprintf(err, errlen, "the trial's arguments exceed %zu bytes", sizeof(o->trial_args));
                return -1;
            }
            memcpy(o->trial_args + o->trial_args_len, argv[i + k], len);
            o->trial_args_len += (uint32_t)len;
            o->n_trial_args++;
        }
        i += value_follows;
    }
    return 0;
}

/* What the options imply beyond their own fields.  0, or -1 with a message. */
static int finish(ctrl_options_t *o, char *err, size_t errlen)
{
    if (world_cli_finish(&o->world, err, errlen) != 0)
        return -1;
    hyq_ctrl_config_t *c = &o->cfg;
    const trial_schedule_t *s = &c->schedule;
    if (!o->seen_duration && c->mode == CTRL_MODE_TRIAL)
        o->duration_s = (s->train_ticks + s->closing_ticks + s->test_ticks) / (double)HYQ_TICK_HZ;
    if (c->mode == CTRL_MODE_TRIAL && o->duration_s <= 0.0) {
        snprintf(err, errlen, "--train + --closing + --test is 0: nothing to run");
        return -1;
    }
    c->trot.speed = (float)o->world.treadmill_speed; /* trot against the belt */
    c->link.seed = (uint32_t)o->world.seed ^ 0x6c696e6bu; /* the trial's seed, its own stream ("link") */
    const uint64_t total_ticks = (uint64_t)llround(o->duration_s * HYQ_TICK_HZ);
    if (o->net_stall_spec && stall_list_parse(o->net_stall_spec, total_ticks, &c->link, err, errlen) != 0)
        return -1;
    if (finish_trace(o, err, errlen) != 0)
        return -1;
    /* Until its first stall a stall only switches the link on (link_age shows it from tick 0); where
     * the link is on anyway (latency, jitter, a trace) it acts from that stall's start. */
    const int link_on = c->link.latency_s > 0.0f || c->link.jitter_s > 0.0f || c->link.per_tick;
    o->net_stall_from = c->link.n_stalls == 0 ? UINT32_MAX : link_on ? c->link.stall[0].start_tick : 0u;
    if (o->test_hook_nan_clock)
        c->test_nan_clock_from_tick = s->train_ticks + s->closing_ticks;
    if (!o->seen_net_seed) /* each trial its own network, unless pinned */
        c->elm.seed = (uint32_t)o->world.seed;
    for (int i = 0; i < o->fault_args.n; i++)
        if (hal_fault_parse(o->fault_args.items[i], &o->faults[i], err, errlen) != 0)
            return -1;
    o->n_faults = o->fault_args.n;
    if (o->no_log && !o->no_plots) {
        snprintf(err, errlen, "--no-log leaves nothing to draw the figures from: add --no-plots");
        return -1;
    }
    return finish_checkpoints(o, err, errlen);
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
    if (rc < 0 || finish(o, err, sizeof(err)) != 0 || keep_trial_args(o, argc, argv, err, sizeof(err)) != 0) {
        fprintf(stderr, "hyq_ctrl: %s\n", err);
        return 2;
    }
    return 0;
}

void ctrl_options_json(json_out_t *j, const ctrl_options_t *o, cli_echo_t which)
{
    cli_echo_json(j, o->table, o->n_table, which);
}

void ctrl_options_realism_json(json_out_t *j, const ctrl_options_t *o)
{
    cli_echo_group(j, o->table, o->n_table, CTRL_GROUP_REALISM);
}

world_options_t ctrl_options_world(const ctrl_options_t *o)
{
    world_options_t w = o->world;
    if (o->cfg.trunk_state != CTRL_TRUNK_STATE_LEG_ODOMETRY)
        w.imu_att_noise_std = w.imu_att_bias_std = w.imu_rate_noise_std = w.imu_rate_bias_std = 0.0;
    return w;
}
