/* The controller tick's pieces against references written here: the net
 * vector's packing (and nothing written past it), the defaults' sources, the
 * NRMSE telemetry recomputed from the telemetry's own y_pred and y_target,
 * the estimated foot forces and trunk height the tick says it used, the
 * poisoned clock's flags, and the torque as the clamped sum of impedance and
 * trunk torques. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <errno.h>
#include <math.h>
#include <string.h>

#include "controller.h"
#include "grf_estimate.h"
#include "hyq_robot_params.h"
#include "hyq_timing.h"
#include "leg_odometry.h"
#include "rse.h"
#include "trunk_ctrl.h"
#include "trot_start.h"

static hyq_ctrl_t g_a, g_b;

static const float EFFORT[HYQ_NUM_JOINTS] = HYQ_JOINT_EFFORT_INIT;

static void test_pack_and_unpack_map_each_joint_and_stay_in_bounds(void **state)
{
    (void)state;
    float q[HYQ_NUM_JOINTS], qd[HYQ_NUM_JOINTS];
    for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
        q[j] = 1.0f + (float)j;
        qd[j] = 100.0f + (float)j;
    }
    float buf[ELM_NUM_OUTPUTS + 8];
    for (int i = 0; i < ELM_NUM_OUTPUTS + 8; i++)
        buf[i] = -5.0f;
    float *y = &buf[4];
    hyq_ctrl_pack_net(q, qd, y);
    for (int leg = 0; leg < HYQ_NUM_LEGS; leg++) {
        assert_true(y[2 * leg] == q[3 * leg + HYQ_HFE]);
        assert_true(y[2 * leg + 1] == q[3 * leg + HYQ_KFE]);
        assert_true(y[8 + 2 * leg] == qd[3 * leg + HYQ_HFE]);
        assert_true(y[9 + 2 * leg] == qd[3 * leg + HYQ_KFE]);
    }
    for (int i = 0; i < 4; i++) {
        assert_true(buf[i] == -5.0f);
        assert_true(buf[4 + ELM_NUM_OUTPUTS + i] == -5.0f);
    }
    float qb[HYQ_NUM_JOINTS + 8], qdb[HYQ_NUM_JOINTS + 8];
    for (int i = 0; i < HYQ_NUM_JOINTS + 8; i++)
        qb[i] = qdb[i] = -5.0f;
    hyq_ctrl_unpack_net(y, &qb[4], &qdb[4]);
    for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
        const float wq = (j % 3 == HYQ_HAA) ? -5.0f : q[j];
        const float wqd = (j % 3 == HYQ_HAA) ? -5.0f : qd[j];
        assert_true(qb[4 + j] == wq);
        assert_true(qdb[4 + j] == wqd);
    }
    for (int i = 0; i < 4; i++) {
        assert_true(qb[i] == -5.0f && qdb[i] == -5.0f);
        assert_true(qb[4 + HYQ_NUM_JOINTS + i] == -5.0f && qdb[4 + HYQ_NUM_JOINTS + i] == -5.0f);
    }
}

static void test_defaults_come_from_their_sources(void **state)
{
    (void)state;
    hyq_ctrl_config_t c;
    memset(&c, 0x5a, sizeof(c));
    hyq_ctrl_config_default(&c);
    assert_int_equal(c.schedule.train_ticks, HYQ_S_TO_TICKS(HYQ_TRAIN_S));
    assert_int_equal(c.schedule.closing_ticks, HYQ_S_TO_TICKS(HYQ_CLOSING_S));
    assert_int_equal(c.schedule.test_ticks, HYQ_S_TO_TICKS(HYQ_TEST_S));
    assert_int_equal(c.schedule.warmup_ticks, HYQ_S_TO_TICKS(HYQ_WARMUP_S));
    assert_int_equal(c.delay_start_tick, HYQ_S_TO_TICKS(HYQ_DELAY_AT_S));
    assert_int_equal(c.delay_len_ticks, HYQ_S_TO_TICKS(HYQ_DELAY_FOR_S));
    assert_int_equal(c.delay_ticks, HYQ_DELAY_TICKS);
    assert_int_equal(c.grf_source, CTRL_GRF_LOADCELLS);
    assert_int_equal(c.trunk_state, CTRL_TRUNK_STATE_HAL);
    rse_params_t rse;
    memset(&rse, 0, sizeof(rse));
    rse_params_default(&rse, c.trot.origin_z);
    assert_memory_equal(&rse, &c.rse, sizeof(rse));
    safety_params_t sp;
    memset(&sp, 0, sizeof(sp));
    safety_params_default(&sp);
    assert_memory_equal(&sp, &c.safety, sizeof(sp));
    net_link_params_t lp;
    memset(&lp, 0, sizeof(lp));
    net_link_params_default(&lp);
    assert_memory_equal(&lp, &c.link, sizeof(lp));
}

typedef struct {
    hyq_sensors_t s;
} world_t;

static void world_init(world_t *w, const hyq_ctrl_config_t *cfg)
{
    memset(w, 0, sizeof(*w));
    trot_start_sensors(&w->s, cfg);
}

/* Tracks the references with a lag, feels the commanded torques. */
static void world_step(world_t *w, const hyq_ctrl_telemetry_t *tel, int k)
{
    for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
        w->s.q[j] = 0.5f * (w->s.q[j] + tel->q_des[j]);
        w->s.qd[j] = tel->qd_des[j];
        w->s.tau[j] = 0.3f * tel->tau[j];
    }
    for (int i = 0; i < HYQ_NUM_LEGS; i++)
        w->s.grf[i] = tel->stance_pse[i] ? 400.0f + (float)(k % 7) : 0.0f;
    w->s.trunk_z = 0.55f + 0.001f * (float)(k % 5);
}

static void short_trial(hyq_ctrl_config_t *c)
{
    hyq_ctrl_config_default(c);
    c->schedule.warmup_ticks = 10;
    c->schedule.train_ticks = 300;
    c->schedule.closing_ticks = 100;
    c->schedule.test_ticks = 100;
    c->delay_ticks = 0;
    c->elm.taps = 4;
    c->elm.hidden = 10;
}

static void test_nrmse_is_the_windowed_mean_of_the_rmse_over_the_training_range(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    assert_int_equal(hyq_ctrl_init(&g_a, &cfg), 0);
    const uint32_t window = (uint32_t)lroundf(1.0f / (cfg.trot.freq_hz * cfg.dt));
    static float hist[600];
    float lo = INFINITY, hi = -INFINITY;
    uint32_t count = 0;
    world_t w;
    world_init(&w, &cfg);
    hyq_command_t cmd;
    for (int k = 0; k < 500; k++) {
        hyq_ctrl_step(&g_a, &w.s, (uint64_t)k * 4000u, &cmd);
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_a);
        assert_int_equal(tel->safe_mode, 0);
        const trial_tick_t when = trial_schedule_at(&cfg.schedule, (uint32_t)k);
        assert_int_equal(tel->phase, (uint8_t)when.phase);
        assert_int_equal(tel->fault, 0);
        if (!when.net_runs) {
            assert_true(tel->nrmse == 0.0f && tel->nrmse_avg == 0.0f);
        } else {
            float sq = 0.0f;
            for (int i = 0; i < ELM_NUM_OUTPUTS; i++) {
                if (when.phase == PHASE_TRAINING) {
                    lo = fminf(lo, tel->y_target[i]);
                    hi = fmaxf(hi, tel->y_target[i]);
                }
                const float e = tel->y_pred[i] - tel->y_target[i];
                sq += e * e;
            }
            const float n = sqrtf(sq / (float)ELM_NUM_OUTPUTS) / (hi - lo);
            hist[count++] = n;
            assert_float_equal(tel->nrmse, n, 1e-6f * n + 1e-9f);
            const uint32_t m = count < window ? count : window;
            double s = 0.0;
            for (uint32_t i = count - m; i < count; i++)
                s += hist[i];
            assert_float_equal(tel->nrmse_avg, (float)(s / m), 1e-4f * (float)(s / m) + 1e-9f);
        }
        world_step(&w, tel, k);
    }
    assert_true(count > 2 * window); /* the window wrapped */
}

static void test_estimated_forces_and_height_are_what_the_tick_used(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    cfg.grf_source = CTRL_GRF_JOINT_TORQUES;
    cfg.trunk_state = CTRL_TRUNK_STATE_LEG_ODOMETRY;
    assert_int_equal(hyq_ctrl_init(&g_a, &cfg), 0);
    leg_odometry_t odo;
    leg_odometry_init(&odo, cfg.trunk.z_des);
    uint8_t prev[HYQ_NUM_LEGS] = { 1, 1, 1, 1 };
    world_t w;
    world_init(&w, &cfg);
    w.s.trunk_rpy[0] = 0.05f;
    w.s.trunk_rpy[1] = -0.03f;
    hyq_command_t cmd;
    int swing_seen = 0;
    for (int k = 0; k < 200; k++) {
        for (int j = 0; j < HYQ_NUM_JOINTS; j++)
            w.s.tau[j] = (k == 0) ? 20.0f + (float)j : w.s.tau[j];
        float fz[HYQ_NUM_LEGS];
        grf_from_torque(w.s.q, w.s.tau, w.s.trunk_rpy[0], w.s.trunk_rpy[1], fz);
        leg_odometry_step(&odo, &w.s, prev);
        hyq_ctrl_step(&g_a, &w.s, (uint64_t)k * 4000u, &cmd);
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_a);
        assert_int_equal(tel->safe_mode, 0);
        for (int i = 0; i < HYQ_NUM_LEGS; i++)
            assert_true(tel->grf_used[i] == fz[i]);
        assert_true(tel->trunk_z_used == odo.z);
        assert_true(tel->trunk_zd_used == odo.zd);
        assert_true(tel->trunk_z_used != w.s.trunk_z);
        memcpy(prev, tel->stance, sizeof(prev));
        for (int i = 0; i < HYQ_NUM_LEGS; i++)
            swing_seen |= tel->stance[i] == 0;
        world_step(&w, tel, k);
        w.s.trunk_rpy[0] = 0.05f;
        w.s.trunk_rpy[1] = -0.03f;
    }
    assert_true(swing_seen);
}

static void test_torque_is_the_clamped_sum_of_compliance_and_trunk(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    assert_int_equal(hyq_ctrl_init(&g_a, &cfg), 0);
    world_t w;
    world_init(&w, &cfg);
    hyq_command_t cmd;
    int trunk_nonzero = 0;
    static trunk_ctrl_t trunk;
    trunk_ctrl_init(&trunk, &cfg.trunk, cfg.dt);
    for (int k = 0; k < 400; k++) {
        const hyq_sensors_t s = w.s;
        hyq_ctrl_step(&g_a, &s, (uint64_t)k * 4000u, &cmd);
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_a);
        assert_int_equal(tel->safe_mode, 0);
        float ts[HYQ_NUM_JOINTS];
        trunk_ctrl_step(&trunk, &s, tel->stance, ts);
        for (int j = 0; j < HYQ_NUM_JOINTS; j++)
            assert_true(tel->tau_s[j] == ts[j]);
        float tf[HYQ_NUM_JOINTS];
        impedance_torque(&cfg.imp, tel->stance, tel->q_des, tel->qd_des, s.q, s.qd, tf);
        for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
            const float t = fminf(fmaxf(tf[j] + tel->tau_s[j], -EFFORT[j]), EFFORT[j]);
            assert_true(cmd.tau[j] == t);
            trunk_nonzero |= tel->tau_s[j] != 0.0f;
        }
        world_step(&w, tel, k);
    }
    assert_true(trunk_nonzero);
}

static void test_poisoned_clock_flips_the_generator_flags(void **state)
{
    (void)state;
    hyq_ctrl_config_t ca, cb;
    short_trial(&ca);
    ca.mode = CTRL_MODE_TARGET;
    cb = ca;
    cb.test_nan_clock_from_tick = 20;
    assert_int_equal(hyq_ctrl_init(&g_a, &ca), 0);
    assert_int_equal(hyq_ctrl_init(&g_b, &cb), 0);
    world_t w;
    world_init(&w, &ca);
    hyq_command_t cmd;
    for (int k = 0; k < 60; k++) {
        hyq_ctrl_step(&g_a, &w.s, (uint64_t)k * 4000u, &cmd);
        hyq_ctrl_step(&g_b, &w.s, (uint64_t)k * 4000u, &cmd);
        const hyq_ctrl_telemetry_t *ta = hyq_ctrl_telemetry(&g_a);
        const hyq_ctrl_telemetry_t *tb = hyq_ctrl_telemetry(&g_b);
        for (int i = 0; i < HYQ_NUM_LEGS; i++) {
            if (k < 20)
                assert_int_equal(tb->stance_pse[i], ta->stance_pse[i]);
            else
                assert_int_equal(tb->stance_pse[i], ta->stance_pse[i] ? 0 : 1);
        }
        for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
            assert_true((k < 20) == !isnan(tb->q_target[j]));
            assert_true((k < 20) == !isnan(tb->qd_target[j]));
        }
        world_step(&w, ta, k);
    }
}

/* The RSE flags the tick reports are a reference RSE's on the same q_des. */
static void test_rse_flags_are_the_estimators_on_the_references(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    cfg.stance = CTRL_STANCE_RSE;
    assert_int_equal(hyq_ctrl_init(&g_a, &cfg), 0);
    static rse_t rse;
    rse_init(&rse, &cfg.rse);
    world_t w;
    world_init(&w, &cfg);
    hyq_command_t cmd;
    int flips = 0;
    for (int k = 0; k < 300; k++) {
        hyq_ctrl_step(&g_a, &w.s, (uint64_t)k * 4000u, &cmd);
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_a);
        uint8_t st[HYQ_NUM_LEGS];
        rse_step(&rse, tel->q_des, st);
        for (int i = 0; i < HYQ_NUM_LEGS; i++) {
            assert_int_equal(tel->stance_rse[i], st[i]);
            assert_int_equal(tel->stance[i], st[i]);
            flips += st[i] == 0;
        }
        world_step(&w, tel, k);
    }
    assert_true(flips > 0);
}

/* The disturbance is on exactly in [start, start + len) and only if K > 0;
 * K = 1 delays the command by one tick. */
static void test_delay_window_edges_and_one_tick(void **state)
{
    (void)state;
    for (uint32_t K = 0; K <= 1; K++) {
        hyq_ctrl_config_t cfg;
        short_trial(&cfg);
        cfg.mode = CTRL_MODE_TARGET;
        cfg.delay_start_tick = 30;
        cfg.delay_len_ticks = 5;
        cfg.delay_ticks = K;
        assert_int_equal(hyq_ctrl_init(&g_a, &cfg), 0);
        world_t w;
        world_init(&w, &cfg);
        hyq_command_t cmd;
        float prev_target[HYQ_NUM_JOINTS] = { 0 };
        for (int k = 0; k < 40; k++) {
            hyq_ctrl_step(&g_a, &w.s, (uint64_t)k * 4000u, &cmd);
            const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_a);
            const int on = (K > 0u) && (k >= 30) && (k < 35);
            assert_int_equal(tel->delay_active, on);
            for (int j = 0; j < HYQ_NUM_JOINTS; j++)
                if (j % 3 != HYQ_HAA)
                    assert_true(tel->q_des[j] == (on ? prev_target[j] : tel->q_target[j]));
            memcpy(prev_target, tel->q_target, sizeof(prev_target));
            world_step(&w, tel, k);
        }
    }
}

/* The NRMSE window is one gait period: 1 tick and CTRL_NRMSE_MAX_WINDOW
 * ticks are the limits, both accepted; one more is refused. */
static void test_gait_period_window_limits(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    cfg.trot.freq_hz = 1.0f / cfg.dt;
    assert_int_equal(hyq_ctrl_init(&g_a, &cfg), 0);
    assert_int_equal(g_a.nrmse_window, 1u);
    cfg.trot.freq_hz = 1.0f / ((float)CTRL_NRMSE_MAX_WINDOW * cfg.dt);
    assert_int_equal(hyq_ctrl_init(&g_a, &cfg), 0);
    assert_int_equal(g_a.nrmse_window, (uint32_t)CTRL_NRMSE_MAX_WINDOW);
    cfg.trot.freq_hz = 1.0f / ((float)(CTRL_NRMSE_MAX_WINDOW + 1) * cfg.dt);
    assert_int_equal(hyq_ctrl_init(&g_a, &cfg), -EINVAL);
    /* a negative tick is refused even where the period would come out right */
    cfg.trot.freq_hz = -2.0f;
    cfg.dt = -HYQ_TICK_S_F;
    assert_int_equal(hyq_ctrl_init(&g_a, &cfg), -EINVAL);
}

/* An input fault: safe mode, its telemetry flags and the generator's
 * references of this tick (the clock keeps running). */
static void test_safe_mode_telemetry_keeps_the_clock(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    assert_int_equal(hyq_ctrl_init(&g_a, &cfg), 0);
    trot_gen_t g;
    trot_gen_init(&g, &cfg.trot, cfg.dt);
    world_t w;
    world_init(&w, &cfg);
    hyq_command_t cmd;
    for (int k = 0; k < 40; k++) {
        if (k >= 25)
            w.s.q[4] = NAN;
        trot_output_t o;
        trot_gen_step(&g, &o);
        hyq_ctrl_step(&g_a, &w.s, (uint64_t)k * 4000u, &cmd);
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_a);
        assert_int_equal(tel->tick, (uint32_t)k);
        assert_int_equal(tel->safe_mode, k >= 25 ? 1 : 0);
        assert_true((tel->fault != 0) == (k >= 25));
        for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
            assert_true(tel->q_target[j] == o.q_d[j]);
            assert_true(tel->qd_target[j] == o.qd_d[j]);
            assert_true(tel->tau[j] == cmd.tau[j]);
        }
        for (int i = 0; i < HYQ_NUM_LEGS; i++)
            assert_int_equal(tel->stance_pse[i], o.stance[i]);
        if (k >= 25) {
            assert_true(tel->nrmse == 0.0f);
            for (int i = 0; i < ELM_NUM_OUTPUTS; i++)
                assert_true(tel->y_pred[i] == 0.0f);
        }
        world_step(&w, tel, k);
        w.s.q[4] = 0.5f * w.s.q[4];
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_pack_and_unpack_map_each_joint_and_stay_in_bounds),
        cmocka_unit_test(test_defaults_come_from_their_sources),
        cmocka_unit_test(test_nrmse_is_the_windowed_mean_of_the_rmse_over_the_training_range),
        cmocka_unit_test(test_estimated_forces_and_height_are_what_the_tick_used),
        cmocka_unit_test(test_torque_is_the_clamped_sum_of_compliance_and_trunk),
        cmocka_unit_test(test_poisoned_clock_flips_the_generator_flags),
        cmocka_unit_test(test_rse_flags_are_the_estimators_on_the_references),
        cmocka_unit_test(test_delay_window_edges_and_one_tick),
        cmocka_unit_test(test_gait_period_window_limits),
        cmocka_unit_test(test_safe_mode_telemetry_keeps_the_clock),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
