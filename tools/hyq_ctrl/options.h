/*
 * options.h - hyq_ctrl's command line: its one option table (options.c) and
 * what the table fills: the controller's configuration, the simulated world's
 * options and the program's own settings.  Each row binds the field it sets,
 * in that field's unit (seconds on the command line become ticks in the row).
 */
#ifndef HYQ_CTRL_OPTIONS_H
#define HYQ_CTRL_OPTIONS_H

#include <limits.h>
#include <stdint.h>

#include "cli.h"
#include "controller.h"
#include "hal_fault.h"
#include "json_out.h"
#include "latency_trace.h"
#include "world.h"

#define CTRL_MAX_OPTIONS 72 /* rows of the table (a static assertion says when it is full) */
#define CTRL_MAX_CHECKPOINTS 16   /* --checkpoint-at times */
#define CTRL_TRIAL_ARGS_BYTES 4096 /* the trial's own arguments, NUL-separated (in a checkpoint) */
/* The group of the realism factors' rows in the echo (docs/realism.md). */
#define CTRL_GROUP_REALISM "realism"

typedef struct {
    /* what the trial is built from */
    hyq_ctrl_config_t cfg;
    world_options_t world;
    hal_fault_spec_t faults[HAL_FAULT_MAX];
    int n_faults;
    /* the program's own */
    const char *hal_spec, *out_dir, *lcm_url, *rerun_addr, *bus_auth_keyfile;
    int quiet, no_plots, realtime;
    int no_log;                        /* --no-log: summary.json only */
    int test_hook_nan_clock;           /* the test hook's flag: cfg.test_nan_clock_from_tick from it */
    int seen_duration, seen_net_seed, seen_latency, seen_trace_offset;
    /* the network link's stalls and trace (cfg.link.stall, cfg.link.per_tick from them) */
    const char *net_stall_spec;        /* --net-stall */
    uint32_t net_stall_from;           /* the tick --net-stall acts from (a resume's bound, finish()) */
    const char *latency_trace_path;    /* --latency-trace */
    const char *latency_trace_name, *latency_trace_run; /* echoed: its file name, its header's run */
    uint32_t latency_trace_offset;     /* its row at tick 0 */
    latency_trace_t trace;             /* read by ctrl_options_parse (rows 0 without the option) */
    cli_list_t fault_args;
    double duration_s;                 /* the trial's length */
    /* checkpoints (docs/checkpoints.md, "The program") */
    const char *checkpoint_at, *checkpoint_dir, *resume_path;
    int checkpoint_stop;               /* end the trial at its last checkpoint (a prefix to fork from) */
    uint64_t checkpoint_ticks[CTRL_MAX_CHECKPOINTS]; /* ascending */
    int n_checkpoints;
    /* the arguments that decide the trial (the program's own left out), as
     * given, NUL-separated: what a checkpoint carries to be resumed with */
    char trial_args[CTRL_TRIAL_ARGS_BYTES];
    uint32_t trial_args_len, n_trial_args;
    char urdf[PATH_MAX + 64];          /* default model: next to the executable */
    cli_option_t table[CTRL_MAX_OPTIONS]; /* points into this struct: keep it in place */
    size_t n_table;
} ctrl_options_t;

/* 0: run the trial; 1: --help printed (exit 0); 2: bad input, one line
 * printed on stderr (exit 2). */
int ctrl_options_parse(ctrl_options_t *o, int argc, char **argv);
/* The options as JSON members (which: the whole record, or the head of summary.json). */
void ctrl_options_json(json_out_t *j, const ctrl_options_t *o, cli_echo_t which);
/* The realism factors as they were set: the "realism" object (of the options
 * record and of summary.json). */
void ctrl_options_realism_json(json_out_t *j, const ctrl_options_t *o);
/* The world the trial builds: the options' world, with the IMU model of the
 * realism factors only under --trunk-state=estimate. */
world_options_t ctrl_options_world(const ctrl_options_t *o);

#endif
