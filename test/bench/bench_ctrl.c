/*
 * bench_ctrl - median wall time of one whole firmware tick (hyq_ctrl_step)
 * at the paper's N = M = 80, in the three kinds of tick a trial has:
 * training (forward + RLS), prediction (forward only), target mode (no network).
 * The world is a stand-in that tracks the commands (the tick's cost does not
 * depend on the physics).  Prints one JSON object; values in ns.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "controller.h"
#include "standing_pose.h"

#define TICKS 20000

static hyq_ctrl_t g_ctrl;
static double g_samples[TICKS];

static double now_ns(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return 1e9 * (double)ts.tv_sec + (double)ts.tv_nsec;
}

static int cmp(const void *a, const void *b)
{
    const double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double median_tick_ns(ctrl_mode_t mode, uint32_t train_ticks)
{
    hyq_ctrl_config_t cfg;
    hyq_ctrl_config_default(&cfg);
    cfg.mode = mode;
    cfg.schedule.warmup_ticks = 0;
    cfg.schedule.train_ticks = train_ticks;
    cfg.schedule.closing_ticks = 0;
    cfg.schedule.test_ticks = 10 * TICKS;
    cfg.delay_ticks = 0;
    if (hyq_ctrl_init(&g_ctrl, &cfg) != 0)
        exit(1);
    hyq_sensors_t s;
    static const float stand[HYQ_NUM_JOINTS] = HYQ_STANDING_POSE_INIT;
    memset(&s, 0, sizeof(s));
    memcpy(s.q, stand, sizeof(s.q));
    s.trunk_z = cfg.trunk.z_des;
    s.fresh = HYQ_FRESH_ALL;
    hyq_command_t cmd;
    for (uint32_t k = 0; k < TICKS; k++) {
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_ctrl);
        if (k > 0) {
            memcpy(s.q, tel->q_des, sizeof(s.q));
            for (int i = 0; i < HYQ_NUM_LEGS; i++)
                s.grf[i] = tel->stance_pse[i] ? 400.0f : 0.0f;
        }
        const double t0 = now_ns();
        hyq_ctrl_step(&g_ctrl, &s, (uint64_t)k * 4000u, &cmd);
        g_samples[k] = now_ns() - t0;
        if (hyq_ctrl_telemetry(&g_ctrl)->safe_mode) {
            fprintf(stderr, "bench_ctrl: the controller went to its safe mode (fault %d): not a real tick\n",
                    hyq_ctrl_telemetry(&g_ctrl)->fault);
            exit(1);
        }
    }
    qsort(g_samples, TICKS, sizeof(g_samples[0]), cmp);
    return g_samples[TICKS / 2];
}

int main(void)
{
    const double train = median_tick_ns(CTRL_MODE_TRIAL, 10 * TICKS);
    const double predict = median_tick_ns(CTRL_MODE_TRIAL, 0);
    const double target = median_tick_ns(CTRL_MODE_TARGET, 0);
    printf("{\"ctrl_tick_training_ns\": %.0f, \"ctrl_tick_prediction_ns\": %.0f, "
           "\"ctrl_tick_target_mode_ns\": %.0f, \"ctrl_state_bytes\": %zu}\n",
           train, predict, target, sizeof(hyq_ctrl_t));
    return 0;
}
