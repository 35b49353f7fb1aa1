/*
 * options.h - hyq_ctrl's command line: its one option table (options.c) and
 * what the table fills: the controller's configuration, the simulated world's
 * options and the program's own settings.  Seconds on the command line become
 * ticks here, once.
 */
#ifndef HYQ_CTRL_OPTIONS_H
#define HYQ_CTRL_OPTIONS_H

#include <limits.h>
#include <stdint.h>

#include "cli.h"
#include "controller.h"
#include "hal_fault.h"
#include "json_out.h"
#include "world.h"

#define CTRL_MAX_OPTIONS 48

typedef struct {
    /* what the trial is built from */
    hyq_ctrl_config_t cfg;
    world_options_t world;
    hal_fault_spec_t faults[HAL_FAULT_MAX];
    int n_faults;
    /* the program's own */
    const char *hal_spec, *out_dir, *lcm_url, *rerun_addr;
    int quiet, no_plots, realtime;
    cli_list_t fault_args;
    double duration_s;                 /* the trial's length */
    char urdf[PATH_MAX + 64];          /* default model: next to the executable */
    /* the command line's values in its units, before they become cfg */
    struct {
        int mode, stance, input_mode, seen_duration, seen_net_seed;
        double train_s, closing_s, test_s, delay_at_s, delay_for_s, freq_hz, alpha, trunk_mass, trunk_ki;
        uint64_t delay_ticks, hidden, taps, net_seed;
        const char *trunk_com;
        /* realism factors (docs/realism.md), all off by default */
        double latency_ms, jitter_ms, imu_noise, imu_bias, gyro_noise, gyro_bias;
        int grf_source, trunk_state, hook_nan_clock;
    } cl;
    cli_option_t table[CTRL_MAX_OPTIONS]; /* points into this struct: keep it in place */
    size_t n_table;
    size_t realism_first, realism_end;    /* the rows echoed as the "realism" object */
} ctrl_options_t;

/* 0: run the trial; 1: --help printed (exit 0); 2: bad input, one line
 * printed on stderr (exit 2). */
int ctrl_options_parse(ctrl_options_t *o, int argc, char **argv);
/* The options as JSON members (summary_only: those at the head of summary.json). */
void ctrl_options_json(json_out_t *j, const ctrl_options_t *o, int summary_only);
/* The realism factors as they were set: the "realism" object (of the options
 * record and of summary.json). */
void ctrl_options_realism_json(json_out_t *j, const ctrl_options_t *o);

#endif
