/*
 * The whole controller tick at the HAL seam: a fake world that tracks the
 * commanded joints perfectly and reports foot forces from the stance flags
 * stands in for the robot; the clock is a tick counter.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <math.h>
#include <string.h>

#include "controller.h"
#include "leg_kinematics.h"
#include "standing_pose.h"
#include "trot_start.h"

typedef struct {
    hyq_sensors_t s;
    uint64_t now_us;
} fake_world_t;

static void world_init(fake_world_t *w, const hyq_ctrl_config_t *cfg)
{
    memset(w, 0, sizeof(*w));
    trot_start_sensors(&w->s, cfg);
}

/* Perfect tracking of the last references; 400 N on stance feet. */
static void world_step(fake_world_t *w, const hyq_ctrl_telemetry_t *tel)
{
    memcpy(w->s.q, tel->q_des, sizeof(w->s.q));
    memcpy(w->s.qd, tel->qd_des, sizeof(w->s.qd));
    for (int i = 0; i < HYQ_NUM_LEGS; i++)
        w->s.grf[i] = tel->stance_pse[i] ? 400.0f : 0.0f;
    w->now_us += 4000u;
}

static hyq_ctrl_t g_ctrl_a, g_ctrl_b; /* large: static storage */

static void short_trial(hyq_ctrl_config_t *cfg)
{
    hyq_ctrl_config_default(cfg);
    cfg->schedule.warmup_ticks = 10;
    cfg->schedule.train_ticks = 2000;
    cfg->schedule.closing_ticks = 500;
    cfg->schedule.test_ticks = 500;
    cfg->delay_start_tick = 2800;
    cfg->delay_len_ticks = 50;
    cfg->delay_ticks = 5;
}

static void test_target_mode_never_uses_the_network(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    hyq_ctrl_config_default(&cfg);
    cfg.mode = CTRL_MODE_TARGET;
    cfg.delay_ticks = 0;
    assert_int_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    fake_world_t w;
    world_init(&w, &cfg);
    hyq_command_t cmd;
    for (int k = 0; k < 1000; k++) {
        hyq_ctrl_step(&g_ctrl_a, &w.s, w.now_us, &cmd);
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_ctrl_a);
        assert_false(tel->trained);
        assert_false(tel->net_drives);
        /* HFE/KFE are the generator's; HAA its law, which gives the generator's HAA */
        for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
            const float tol = j % 3 == HYQ_HAA ? 1e-5f : 0.0f;
            assert_float_equal(tel->q_des[j], tel->q_target[j], tol);
        }
        assert_memory_equal(tel->stance, tel->stance_pse, sizeof(tel->stance));
        for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
            assert_true(isfinite(cmd.tau[j]));
            assert_true(fabsf(cmd.tau[j]) <= 150.0f);
        }
        world_step(&w, tel);
    }
}

static void test_trial_phases_drive_and_delay(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    assert_int_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    fake_world_t w;
    world_init(&w, &cfg);
    hyq_command_t cmd;
    static float pred_hist[3000][ELM_NUM_OUTPUTS];
    for (uint32_t k = 0; k < 3000; k++) {
        hyq_ctrl_step(&g_ctrl_a, &w.s, w.now_us, &cmd);
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_ctrl_a);
        memcpy(pred_hist[k], tel->y_pred, sizeof(tel->y_pred));
        assert_int_equal(tel->tick, k);
        if (k < 2000) {
            assert_int_equal(tel->phase, PHASE_TRAINING);
            assert_int_equal(tel->trained, k >= 10);
            for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
                const float tol = j % 3 == HYQ_HAA ? 1e-5f : 0.0f;
                assert_float_equal(tel->q_des[j], tel->q_target[j], tol);
            }
        } else {
            assert_true(tel->net_drives);
            /* HFE/KFE come from the network (delayed in the window), HAA from its law on them */
            const uint32_t src = tel->delay_active ? k - 5 : k;
            assert_int_equal(tel->delay_active, k >= 2800 && k < 2850);
            for (int leg = 0; leg < HYQ_NUM_LEGS; leg++) {
                const float y = leg == HYQ_LF || leg == HYQ_LH ? cfg.trot.origin_y : -cfg.trot.origin_y;
                float haa, haa_d;
                leg_haa_for_lateral(leg, y, &tel->q_des[HYQ_JIDX(leg, 0)], &tel->qd_des[HYQ_JIDX(leg, 0)], &haa, &haa_d);
                assert_float_equal(tel->q_des[HYQ_JIDX(leg, HYQ_HAA)], haa, 0.0f);
                assert_float_equal(tel->qd_des[HYQ_JIDX(leg, HYQ_HAA)], haa_d, 0.0f);
                assert_float_equal(tel->q_des[HYQ_JIDX(leg, HYQ_HFE)], pred_hist[src][2 * leg], 0.0f);
                assert_float_equal(tel->qd_des[HYQ_JIDX(leg, HYQ_KFE)], pred_hist[src][8 + 2 * leg + 1], 0.0f);
            }
            if (k >= 2500)
                assert_false(tel->trained);
        }
        world_step(&w, tel);
    }
    /* the network learned the target from the foot forces of the fake world */
    assert_true(hyq_ctrl_telemetry(&g_ctrl_a)->nrmse_avg < 0.1f);
}

static void test_rse_arm_uses_rse_flags(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    cfg.stance = CTRL_STANCE_RSE;
    assert_int_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    fake_world_t w;
    world_init(&w, &cfg);
    hyq_command_t cmd;
    int differ = 0;
    for (uint32_t k = 0; k < 600; k++) {
        hyq_ctrl_step(&g_ctrl_a, &w.s, w.now_us, &cmd);
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_ctrl_a);
        assert_memory_equal(tel->stance, tel->stance_rse, sizeof(tel->stance));
        differ |= memcmp(tel->stance_rse, tel->stance_pse, sizeof(tel->stance)) != 0;
        world_step(&w, tel);
    }
    assert_true(differ); /* RSE lags PSE: the arms really differ */
}

static void test_same_inputs_same_outputs_bit_for_bit(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    assert_int_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    assert_int_equal(hyq_ctrl_init(&g_ctrl_b, &cfg), 0);
    fake_world_t w;
    world_init(&w, &cfg);
    hyq_command_t ca, cb;
    for (uint32_t k = 0; k < 2600; k++) {
        hyq_ctrl_step(&g_ctrl_a, &w.s, w.now_us, &ca);
        hyq_ctrl_step(&g_ctrl_b, &w.s, w.now_us, &cb);
        assert_memory_equal(&ca, &cb, sizeof(ca));
        world_step(&w, hyq_ctrl_telemetry(&g_ctrl_a));
    }
}

/* A world that knows nothing of the gait clock: it tracks the commanded joints
 * perfectly, loads a foot (400 N) while its commanded height is within 1 cm of
 * the nominal stance height, and its torque sensors read the last command. */
static void world_step_clockless(fake_world_t *w, const hyq_ctrl_config_t *cfg, const hyq_ctrl_telemetry_t *tel)
{
    memcpy(w->s.q, tel->q_des, sizeof(w->s.q));
    memcpy(w->s.qd, tel->qd_des, sizeof(w->s.qd));
    memcpy(w->s.tau, tel->tau, sizeof(w->s.tau));
    for (int i = 0; i < HYQ_NUM_LEGS; i++) {
        float p[3];
        leg_fk(i, &tel->q_des[HYQ_JIDX(i, 0)], p);
        w->s.grf[i] = p[2] < cfg->trot.origin_z + 0.01f ? 400.0f : 0.0f;
    }
    w->now_us += 4000u;
}

/* Runs the trial twice, the second time with the clock poisoned from the test
 * phase on (the test hook); returns the number of ticks whose commands,
 * references, predictions or flags differ. */
static int ticks_differing_under_the_nan_clock(hyq_ctrl_config_t *cfg)
{
    const uint32_t test0 = cfg->schedule.train_ticks + cfg->schedule.closing_ticks;
    const uint32_t end = test0 + cfg->schedule.test_ticks;
    hyq_ctrl_config_t poisoned = *cfg;
    poisoned.test_nan_clock_from_tick = test0;
    assert_int_equal(hyq_ctrl_init(&g_ctrl_a, cfg), 0);
    assert_int_equal(hyq_ctrl_init(&g_ctrl_b, &poisoned), 0);
    fake_world_t wa, wb;
    world_init(&wa, cfg);
    world_init(&wb, cfg);
    int differ = 0;
    for (uint32_t k = 0; k < end; k++) {
        hyq_command_t ca, cb;
        hyq_ctrl_step(&g_ctrl_a, &wa.s, wa.now_us, &ca);
        hyq_ctrl_step(&g_ctrl_b, &wb.s, wb.now_us, &cb);
        const hyq_ctrl_telemetry_t *ta = hyq_ctrl_telemetry(&g_ctrl_a), *tb = hyq_ctrl_telemetry(&g_ctrl_b);
        assert_false(ta->safe_mode);
        if (k >= test0) /* the hook really fired: the targets are NaN */
            assert_true(isnan(tb->q_target[0]) && isnan(tb->y_target[5]));
        else
            assert_memory_equal(ta->q_target, tb->q_target, sizeof(ta->q_target));
        differ += memcmp(&ca, &cb, sizeof(ca)) != 0 || memcmp(ta->q_des, tb->q_des, sizeof(ta->q_des)) != 0 ||
                  memcmp(ta->qd_des, tb->qd_des, sizeof(ta->qd_des)) != 0 ||
                  memcmp(ta->y_pred, tb->y_pred, sizeof(ta->y_pred)) != 0 ||
                  memcmp(ta->stance, tb->stance, sizeof(ta->stance)) != 0 ||
                  memcmp(ta->stance_rse, tb->stance_rse, sizeof(ta->stance_rse)) != 0 ||
                  memcmp(ta->tau_s, tb->tau_s, sizeof(ta->tau_s)) != 0;
        world_step_clockless(&wa, cfg, ta);
        world_step_clockless(&wb, cfg, tb);
    }
    return differ;
}

/* Issue 11, item 1: once the network drives alone, nothing derived from the
 * trot generator reaches the motors, the trunk controller or the RSE of an
 * RSE trial: with every generator output NaN the trial is bit-identical. */
static void test_rse_trial_is_bit_identical_without_the_clock(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    cfg.stance = CTRL_STANCE_RSE;
    assert_int_equal(ticks_differing_under_the_nan_clock(&cfg), 0);
}

/* ... also with every realism factor on (latency, a network stall in the test
 * phase, torque-based GRF, leg odometry). */
static void test_rse_trial_is_clock_free_with_the_realism_factors(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    cfg.stance = CTRL_STANCE_RSE;
    cfg.link.latency_s = 0.006f;
    cfg.link.jitter_s = 0.003f;
    cfg.link.stall[0].start_tick = 2600u;
    cfg.link.stall[0].ticks = 75u;
    cfg.link.n_stalls = 1u;
    cfg.grf_source = CTRL_GRF_JOINT_TORQUES;
    cfg.trunk_state = CTRL_TRUNK_STATE_LEG_ODOMETRY;
    assert_int_equal(ticks_differing_under_the_nan_clock(&cfg), 0);
}

/* The control: the PSE arm does use the clock, so the hook changes its trial
 * from the first poisoned tick on (the hook can detect a dependence). */
static void test_pse_trial_depends_on_the_clock(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    cfg.stance = CTRL_STANCE_PSE;
    assert_int_equal(ticks_differing_under_the_nan_clock(&cfg), (int)cfg.schedule.test_ticks);
}

/* With the link on, the motors get the network's output of `age` ticks ago,
 * the freshest that has arrived; 6 +- 3 ms at 4 ms ticks: 1 to 3 ticks. */
static void test_latency_delivers_the_freshest_arrived_prediction(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    short_trial(&cfg);
    cfg.delay_ticks = 0;
    cfg.link.latency_s = 0.006f;
    cfg.link.jitter_s = 0.003f;
    assert_int_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    fake_world_t w;
    world_init(&w, &cfg);
    static float pred_hist[3000][ELM_NUM_OUTPUTS];
    int seen[4] = { 0 };
    int32_t last_src = -1;
    for (uint32_t k = 0; k < 3000; k++) {
        hyq_command_t cmd;
        hyq_ctrl_step(&g_ctrl_a, &w.s, w.now_us, &cmd);
        const hyq_ctrl_telemetry_t *tel = hyq_ctrl_telemetry(&g_ctrl_a);
        memcpy(pred_hist[k], tel->y_pred, sizeof(tel->y_pred));
        if (tel->net_drives) {
            assert_in_range(tel->link_age, 1, 3);
            seen[tel->link_age]++;
            const int32_t src = (int32_t)k - tel->link_age;
            assert_true(src >= last_src); /* never an older message than before */
            last_src = src;
            for (int leg = 0; leg < HYQ_NUM_LEGS; leg++)
                assert_float_equal(tel->q_des[HYQ_JIDX(leg, HYQ_HFE)], pred_hist[src][2 * leg], 0.0f);
        }
        world_step(&w, tel);
    }
    assert_true(seen[1] > 0 && seen[2] > 0 && seen[3] > 0); /* the jitter spreads the ages */
}

static void test_torques_are_clamped_to_the_urdf_limits(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    hyq_ctrl_config_default(&cfg);
    cfg.mode = CTRL_MODE_TARGET;
    assert_int_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    fake_world_t w;
    world_init(&w, &cfg);
    for (int j = 0; j < HYQ_NUM_JOINTS; j++)
        w.s.qd[j] = (j % 2 ? 40.0f : -40.0f); /* absurd speeds: the PD alone asks 240-480 N m */
    hyq_command_t cmd;
    hyq_ctrl_step(&g_ctrl_a, &w.s, 0, &cmd);
    int saturated = 0;
    for (int j = 0; j < HYQ_NUM_JOINTS; j++) {
        assert_true(fabsf(cmd.tau[j]) <= 150.0f);
        saturated += fabsf(cmd.tau[j]) == 150.0f;
    }
    assert_true(saturated >= 8);
    assert_false(hyq_ctrl_telemetry(&g_ctrl_a)->safe_mode); /* limits are not faults */
}

static void test_bad_config_is_refused(void **state)
{
    (void)state;
    hyq_ctrl_config_t cfg;
    hyq_ctrl_config_default(&cfg);
    cfg.delay_ticks = DELAY_MAX_TICKS;
    assert_int_not_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    hyq_ctrl_config_default(&cfg);
    cfg.dt = 0.0f;
    assert_int_not_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    hyq_ctrl_config_default(&cfg);
    cfg.elm.hidden = ELM_MAX_HIDDEN + 1;
    assert_int_not_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    hyq_ctrl_config_default(&cfg);
    cfg.link.latency_s = 0.3f; /* more messages in flight than the link holds */
    assert_int_not_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
    cfg.link.latency_s = -0.001f;
    assert_int_not_equal(hyq_ctrl_init(&g_ctrl_a, &cfg), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_target_mode_never_uses_the_network),
        cmocka_unit_test(test_trial_phases_drive_and_delay),
        cmocka_unit_test(test_rse_arm_uses_rse_flags),
        cmocka_unit_test(test_same_inputs_same_outputs_bit_for_bit),
        cmocka_unit_test(test_rse_trial_is_bit_identical_without_the_clock),
        cmocka_unit_test(test_rse_trial_is_clock_free_with_the_realism_factors),
        cmocka_unit_test(test_pse_trial_depends_on_the_clock),
        cmocka_unit_test(test_latency_delivers_the_freshest_arrived_prediction),
        cmocka_unit_test(test_torques_are_clamped_to_the_urdf_limits),
        cmocka_unit_test(test_bad_config_is_refused),
    };
    return cmocka_run_group_tests_name("controller", tests, NULL, NULL);
}
