/*
 * test_impedance.c - the joint compliance law and the per-leg choice of the
 * swing or stance gain set (firmware/impedance.c).
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "impedance.h"

static void test_default_gains(void **state)
{
    (void)state;
    impedance_params_t p;
    impedance_params_default(&p);
    const float sw_kp[3] = { 150.0f, 250.0f, 250.0f }, sw_kd[3] = { 12.0f, 8.0f, 6.0f };
    const float st_kp[3] = { 150.0f, 250.0f, 150.0f }, st_kd[3] = { 10.0f, 8.0f, 6.0f };
    for (int j = 0; j < 3; ++j) {
        assert_float_equal(p.swing.kp[j], sw_kp[j], 0.0f);
        assert_float_equal(p.swing.kd[j], sw_kd[j], 0.0f);
        assert_float_equal(p.stance.kp[j], st_kp[j], 0.0f);
        assert_float_equal(p.stance.kd[j], st_kd[j], 0.0f);
    }
}

static void test_law_and_gain_selection(void **state)
{
    (void)state;
    impedance_params_t p;
    /* Distinct gains per joint and set so a wrong pick cannot pass. */
    for (int j = 0; j < 3; ++j) {
        p.swing.kp[j] = 100.0f + 10.0f * (float)j;  p.swing.kd[j] = 1.0f + (float)j;
        p.stance.kp[j] = 200.0f + 10.0f * (float)j; p.stance.kd[j] = 5.0f + (float)j;
    }
    float q_d[HYQ_NUM_JOINTS], qd_d[HYQ_NUM_JOINTS], q[HYQ_NUM_JOINTS], qd[HYQ_NUM_JOINTS];
    for (int i = 0; i < HYQ_NUM_JOINTS; ++i) {
        q_d[i] = 0.1f * (float)i;
        q[i] = 0.1f * (float)i - 0.02f * (float)(i % 5 + 1);
        qd_d[i] = 0.5f - 0.1f * (float)i;
        qd[i] = 0.3f * (float)(i % 3);
    }
    const uint8_t stance[HYQ_NUM_LEGS] = { 1, 0, 0, 1 };
    float tau[HYQ_NUM_JOINTS];
    impedance_torque(&p, stance, q_d, qd_d, q, qd, tau);
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        const impedance_gains_t *g = stance[leg] ? &p.stance : &p.swing;
        for (int j = 0; j < 3; ++j) {
            const int i = HYQ_JIDX(leg, j);
            const float expect = g->kp[j] * (q_d[i] - q[i]) + g->kd[j] * (qd_d[i] - qd[i]);
            assert_float_equal(tau[i], expect, 1e-4f);
        }
    }
    /* A position error alone pulls toward q_d (positive error -> positive torque). */
    for (int i = 0; i < HYQ_NUM_JOINTS; ++i) { q[i] = q_d[i] - 0.1f; qd[i] = qd_d[i]; }
    impedance_torque(&p, stance, q_d, qd_d, q, qd, tau);
    for (int i = 0; i < HYQ_NUM_JOINTS; ++i) assert_true(tau[i] > 0.0f);
    /* Zero error, zero torque. */
    impedance_torque(&p, stance, q_d, qd_d, q_d, qd_d, tau);
    for (int i = 0; i < HYQ_NUM_JOINTS; ++i) assert_float_equal(tau[i], 0.0f, 0.0f);
}

static void test_default_stance_knee_is_softer(void **state)
{
    (void)state;
    impedance_params_t p;
    impedance_params_default(&p);
    float q_d[HYQ_NUM_JOINTS] = { 0 }, zero[HYQ_NUM_JOINTS] = { 0 }, q[HYQ_NUM_JOINTS] = { 0 };
    for (int i = 0; i < HYQ_NUM_JOINTS; ++i) q_d[i] = 0.1f;
    const uint8_t st[HYQ_NUM_LEGS] = { 1, 1, 0, 0 };
    float tau[HYQ_NUM_JOINTS];
    impedance_torque(&p, st, q_d, zero, q, zero, tau);
    assert_float_equal(tau[HYQ_JIDX(HYQ_LF, HYQ_KFE)], 15.0f, 1e-4f);   /* stance 150 */
    assert_float_equal(tau[HYQ_JIDX(HYQ_LH, HYQ_KFE)], 25.0f, 1e-4f);   /* swing 250 */
    assert_float_equal(tau[HYQ_JIDX(HYQ_RF, HYQ_HFE)], 25.0f, 1e-4f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_gains),
        cmocka_unit_test(test_law_and_gain_selection),
        cmocka_unit_test(test_default_stance_knee_is_softer),
    };
    return cmocka_run_group_tests_name("impedance", tests, NULL, NULL);
}
