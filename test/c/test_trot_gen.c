/*
 * test_trot_gen.c - the explicit trot generator (firmware/trot_gen.c):
 * gait pattern, duty factor from the PSE flags, step height, frequency, stance
 * foot motion at 0 and 0.25 m/s, consistency of q_d and qd_d, the start ramp,
 * and the float32 gait clock after many hours.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <cmocka.h>

#include "hyq_timing.h"
#include "leg_kinematics.h"
#include "standing_pose.h"
#include "trot_gen.h"

#define DT HYQ_TICK_S_F            /* the paper's control rate */

/* Steps the generator past its start ramp so the gait has full amplitude. */
static void skip_ramp(trot_gen_t *g, trot_output_t *o)
{
    while (trot_gen_ramp(g) < 1.0f) trot_gen_step(g, o);
}

static void test_defaults_start_at_standing_pose(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    assert_float_equal(p.freq_hz, 1.6f, 0.0f);
    assert_float_equal(p.duty, 0.6f, 0.0f);
    assert_float_equal(p.step_height, 0.10f, 0.0f);
    assert_float_equal(p.speed, 0.0f, 0.0f);
    assert_float_equal(p.origin_x, 0.3708f, 1e-4f);
    assert_float_equal(p.origin_y, 0.3241f, 1e-4f);
    assert_float_equal(p.origin_z, -0.5775f, 1e-4f);
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &p, DT);
    trot_gen_step(&g, &o);                  /* t = 0: ramp factor 0 */
    const float stand[HYQ_NUM_JOINTS] = HYQ_STANDING_POSE_INIT;
    for (int i = 0; i < HYQ_NUM_JOINTS; ++i) {
        assert_float_equal(o.q_d[i], stand[i], 1e-4f);
    }
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) assert_int_equal(o.stance[leg], 1);
}

static void test_ramp_scales_step_height(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &p, DT);
    float max_first_half = 0.0f, max_later = 0.0f;
    const int n_half = (int)(0.5f * p.ramp_s / DT);
    for (int k = 0; k < n_half + 1000; ++k) {
        trot_gen_step(&g, &o);
        const float dz = o.foot_pos[HYQ_LF][2] - p.origin_z;
        if (k < n_half && dz > max_first_half) max_first_half = dz;
        if (k > (int)(p.ramp_s / DT) && dz > max_later) max_later = dz;
    }
    /* Linear ramp: nothing above half the height in the first half second. */
    assert_true(max_first_half <= 0.5f * p.step_height + 1e-6f);
    assert_true(max_first_half > 0.2f * p.step_height);
    assert_float_equal(max_later, p.step_height, 1e-3f);
}

static void test_diagonal_pairs_in_phase_and_antiphase(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    p.speed = 0.25f;
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &p, DT);
    skip_ramp(&g, &o);
    int both_swing = 0;
    for (int k = 0; k < 5000; ++k) {
        trot_gen_step(&g, &o);
        /* LF+RH identical, RF+LH identical, the pairs half a cycle apart. */
        assert_int_equal(o.stance[HYQ_LF], o.stance[HYQ_RH]);
        assert_int_equal(o.stance[HYQ_RF], o.stance[HYQ_LH]);
        assert_float_equal(o.foot_pos[HYQ_LF][2], o.foot_pos[HYQ_RH][2], 1e-6f);
        assert_float_equal(o.foot_pos[HYQ_RF][2], o.foot_pos[HYQ_LH][2], 1e-6f);
        float dphi = o.leg_phase[HYQ_RF] - o.leg_phase[HYQ_LF];
        if (dphi < 0.0f) dphi += 1.0f;
        assert_float_equal(dphi, 0.5f, 1e-5f);
        if (!o.stance[HYQ_LF] && !o.stance[HYQ_RF]) ++both_swing;
    }
    assert_int_equal(both_swing, 0);        /* duty > 0.5: never a flight phase */
}

static void test_duty_factor_from_pse_flags(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &p, DT);
    skip_ramp(&g, &o);
    const int n = 15625;                    /* 100 cycles of 156.25 ticks */
    int stance_ticks[HYQ_NUM_LEGS] = { 0 };
    for (int k = 0; k < n; ++k) {
        trot_gen_step(&g, &o);
        for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) stance_ticks[leg] += o.stance[leg];
    }
    /* The PSE threshold (5 mm) counts the first and last sin^-1(0.05) of the
     * swing arc as stance: expected duty = D + (1 - D) 2 asin(thr/H) / pi. */
    const float expected = p.duty + (1.0f - p.duty) * 2.0f * asinf(p.pse_threshold / p.step_height)
                                    / 3.14159265f;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        const float duty = (float)stance_ticks[leg] / (float)n;
        assert_float_equal(duty, expected, 0.003f);
        print_message("leg %d measured duty %.4f (expected %.4f)\n", leg, (double)duty,
                      (double)expected);
    }
}

static void test_step_height_reached_at_mid_swing(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &p, DT);
    skip_ramp(&g, &o);
    float best = -1.0f, best_phase = 0.0f;
    for (int k = 0; k < 2000; ++k) {
        trot_gen_step(&g, &o);
        const float dz = o.foot_pos[HYQ_RF][2] - p.origin_z;
        if (dz > best) { best = dz; best_phase = o.leg_phase[HYQ_RF]; }
    }
    assert_float_equal(best, 0.10f, 2e-4f);
    assert_float_equal(best_phase, p.duty + 0.5f * (1.0f - p.duty), 0.01f);
}

static void test_frequency_from_lift_offs(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &p, DT);
    skip_ramp(&g, &o);
    int first = -1, last = -1, count = 0;
    uint8_t prev = 1;
    for (int k = 0; k < 20000; ++k) {
        trot_gen_step(&g, &o);
        if (prev && !o.stance[HYQ_LH]) {
            if (first < 0) first = k;
            last = k;
            ++count;
        }
        prev = o.stance[HYQ_LH];
    }
    const float period = (float)(last - first) * DT / (float)(count - 1);
    assert_float_equal(1.0f / period, p.freq_hz, 0.005f);
}

static void test_in_place_stance_foot_is_fixed(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &p, DT);
    for (int k = 0; k < 2000; ++k) {         /* ramp included: fixed from the start */
        trot_gen_step(&g, &o);
        for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
            if (o.leg_phase[leg] >= p.duty) continue;
            const float sx = (leg == HYQ_LF || leg == HYQ_RF) ? 1.0f : -1.0f;
            const float sy = (leg == HYQ_LF || leg == HYQ_LH) ? 1.0f : -1.0f;
            assert_float_equal(o.foot_pos[leg][0], sx * p.origin_x, 1e-6f);
            assert_float_equal(o.foot_pos[leg][1], sy * p.origin_y, 1e-6f);
            assert_float_equal(o.foot_pos[leg][2], p.origin_z, 1e-6f);
            for (int c = 0; c < 3; ++c) assert_float_equal(o.foot_vel[leg][c], 0.0f, 1e-6f);
            for (int j = 0; j < 3; ++j)
                assert_float_equal(o.qd_d[HYQ_JIDX(leg, j)], 0.0f, 1e-5f);
        }
    }
}

static void test_stance_foot_moves_back_at_body_speed(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    p.speed = 0.25f;
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &p, DT);
    skip_ramp(&g, &o);
    float prev_x = 0.0f, prev_s = 1.0f;
    int checked = 0;
    for (int k = 0; k < 2000; ++k) {
        trot_gen_step(&g, &o);
        const float s = o.leg_phase[HYQ_LF];
        if (s < p.duty) {
            assert_float_equal(o.foot_vel[HYQ_LF][0], -0.25f, 1e-6f);
            assert_float_equal(o.foot_pos[HYQ_LF][2], p.origin_z, 1e-6f);
            if (prev_s < s) {                /* consecutive stance ticks */
                assert_float_equal((o.foot_pos[HYQ_LF][0] - prev_x) / DT, -0.25f, 1e-3f);
                ++checked;
            }
        }
        prev_x = o.foot_pos[HYQ_LF][0];
        prev_s = s < p.duty ? s : 1.0f;
    }
    assert_true(checked > 500);
    /* Step length L_s = V D / f = 0.09375 m: touchdown at +L/2, lift-off at -L/2. */
    const float half = 0.5f * 0.25f * 0.6f / 1.6f;
    trot_gen_init(&g, &p, DT);
    skip_ramp(&g, &o);
    float xmin = 1.0f, xmax = -1.0f;
    for (int k = 0; k < 1000; ++k) {
        trot_gen_step(&g, &o);
        const float x = o.foot_pos[HYQ_LF][0] - p.origin_x;
        if (x < xmin) xmin = x;
        if (x > xmax) xmax = x;
    }
    assert_float_equal(xmax, half, 1e-3f);
    assert_float_equal(xmin, -half, 1e-3f);
}

static void test_joint_velocity_matches_finite_difference(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    p.speed = 0.25f;
    trot_gen_t g;
    trot_output_t prev, cur, next;
    trot_gen_init(&g, &p, DT);
    trot_gen_step(&g, &prev);
    trot_gen_step(&g, &cur);
    float worst = 0.0f;
    int checked = 0;
    for (int k = 0; k < 1500; ++k) {          /* covers the ramp and ~4 cycles */
        trot_gen_step(&g, &next);
        for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
            /* The foot velocity jumps at touchdown/lift-off and when the ramp
             * ends: skip windows that straddle a kink. */
            const float s0 = prev.leg_phase[leg], s2 = next.leg_phase[leg];
            const int straddle = (s0 < p.duty) != (s2 < p.duty) || s2 < s0;
            const float t = (float)(k + 1) * DT;
            if (straddle || fabsf(t - p.ramp_s) < 2.0f * DT) continue;
            for (int j = 0; j < 3; ++j) {
                const int i = HYQ_JIDX(leg, j);
                const float fd = (next.q_d[i] - prev.q_d[i]) / (2.0f * DT);
                const float e = fabsf(fd - cur.qd_d[i]);
                if (e > worst) worst = e;
                assert_float_equal(cur.qd_d[i], fd, 0.02f);
                ++checked;
            }
        }
        prev = cur;
        cur = next;
    }
    assert_true(checked > 15000);
    print_message("qd_d vs central difference: worst %.3g rad/s\n", (double)worst);
}

static void test_clock_after_ten_hours(void **state)
{
    (void)state;
    trot_params_t p;
    trot_params_default(&p);
    trot_gen_t g;
    trot_gen_init(&g, &p, DT);
    const uint32_t n = HYQ_S_TO_TICKS(10u * 3600u);    /* 10 h */
    for (uint32_t k = 0; k < n; ++k) trot_gen_advance(&g);
    /* Reference in double from the same float32 increment. */
    const double inc = (double)(p.freq_hz * DT);
    const double total = inc * (double)n;
    const double ref = total - floor(total);
    assert_true(g.phase >= 0.0f && g.phase < 1.0f);
    double err = fabs((double)g.phase - ref);
    if (err > 0.5) err = 1.0 - err;
    print_message("phase after 10 h: %.7f, reference %.7f, error %.2g cycles\n",
                  (double)g.phase, ref, err);
    assert_true(err < 1e-4);
    assert_int_equal(g.ticks, n);
    trot_output_t o;
    trot_gen_step(&g, &o);
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg)
        assert_true(o.leg_phase[leg] >= 0.0f && o.leg_phase[leg] < 1.0f);
    for (int i = 0; i < HYQ_NUM_JOINTS; ++i) assert_true(isfinite(o.q_d[i]));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults_start_at_standing_pose),
        cmocka_unit_test(test_ramp_scales_step_height),
        cmocka_unit_test(test_diagonal_pairs_in_phase_and_antiphase),
        cmocka_unit_test(test_duty_factor_from_pse_flags),
        cmocka_unit_test(test_step_height_reached_at_mid_swing),
        cmocka_unit_test(test_frequency_from_lift_offs),
        cmocka_unit_test(test_in_place_stance_foot_is_fixed),
        cmocka_unit_test(test_stance_foot_moves_back_at_body_speed),
        cmocka_unit_test(test_joint_velocity_matches_finite_difference),
        cmocka_unit_test(test_clock_after_ten_hours),
    };
    return cmocka_run_group_tests_name("trot_gen", tests, NULL, NULL);
}
