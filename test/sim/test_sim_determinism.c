/*
 * test_sim_determinism.c - same configuration and inputs give bit-identical
 * runs, also when two instances are stepped interleaved in one process; the
 * seed changes the sensor noise, and the noise has the configured spread.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <string.h>

#include "sim_test_util.h"

#define TICKS 750

/* PD on the noisy measurement plus an open-loop wobble: exercises contacts,
 * actuator lag and the noise stream. */
static void wobble_tick(hyq_sim_t *s, const double q0[HYQ_SIM_JOINTS], hyq_sim_state_t *st, int k)
{
    double tau[HYQ_SIM_JOINTS];
    test_pd(st, q0, tau);
    for (int j = 0; j < HYQ_SIM_JOINTS; ++j) tau[j] += 20.0 * sin(0.05 * k + j);
    hyq_sim_set_torque(s, tau);
    hyq_sim_step_tick(s);
    hyq_sim_read(s, st);
}

static world_options_t noisy_config(uint64_t seed)
{
    world_options_t c = test_config();
    c.seed = seed;
    c.grf_noise_std = 5.0;
    c.encoder_noise_std = 1e-3;
    c.init_perturb = 0.02;
    return c;
}

static void test_same_config_same_bits(void **state)
{
    (void)state;
    world_options_t c = noisy_config(7);
    hyq_sim_t *a = test_create(&c), *b = test_create(&c);
    assert_non_null(a); assert_non_null(b);
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    hyq_sim_state_t sa, sb;
    hyq_sim_read(a, &sa);
    hyq_sim_read(b, &sb);
    /* Interleaved: instances must not share hidden random state. */
    for (int k = 0; k < TICKS; ++k) {
        wobble_tick(a, q0, &sa, k);
        wobble_tick(b, q0, &sb, k);
        assert_memory_equal(&sa, &sb, sizeof sa);
    }
    /* A third run after the others, alone: same bits again. */
    hyq_sim_t *d = test_create(&c);
    assert_non_null(d);
    hyq_sim_state_t sd;
    hyq_sim_read(d, &sd);
    for (int k = 0; k < TICKS; ++k) wobble_tick(d, q0, &sd, k);
    assert_memory_equal(&sa, &sd, sizeof sa);
    double pa[3], pd[3];
    hyq_sim_foot_pos(a, 2, pa);
    hyq_sim_foot_pos(d, 2, pd);
    assert_memory_equal(pa, pd, sizeof pa);
    hyq_sim_destroy(a); hyq_sim_destroy(b); hyq_sim_destroy(d);
}

static void test_other_seed_other_noise(void **state)
{
    (void)state;
    world_options_t c1 = test_config(), c2 = test_config();
    c1.grf_noise_std = c2.grf_noise_std = 5.0;
    c1.seed = 1;
    c2.seed = 2;
    hyq_sim_t *a = test_create(&c1), *b = test_create(&c2);
    assert_non_null(a); assert_non_null(b);
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    hyq_sim_state_t sa, sb;
    hyq_sim_read(a, &sa);
    hyq_sim_read(b, &sb);
    int differ = 0;
    double sum2 = 0.0, sum = 0.0;
    int n = 0;
    for (int k = 0; k < TICKS; ++k) {
        test_pd_tick(a, q0, &sa);
        test_pd_tick(b, q0, &sb);
        for (int l = 0; l < HYQ_SIM_FEET; ++l) {
            /* No encoder noise, no perturbation: the physics is identical ... */
            assert_memory_equal(&sa.grf_true[l], &sb.grf_true[l], sizeof(double));
            /* ... the measured forces are not. */
            differ += sa.grf[l] != sb.grf[l];
            const double e = sa.grf[l] - sa.grf_true[l];
            sum += e;
            sum2 += e * e;
            ++n;
        }
    }
    assert_true(differ > 0.99 * n);
    const double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
    assert_true(fabs(mean) < 0.5);                /* 5 N / sqrt(3000) ~ 0.1 N */
    assert_true(fabs(sd - 5.0) < 0.4);
    hyq_sim_destroy(a); hyq_sim_destroy(b);
}

static void test_encoder_noise_spread(void **state)
{
    (void)state;
    /* Same world with and without encoder noise, torques that do not depend on
     * the measurement: the physics is identical, the difference is the noise. */
    world_options_t c = test_config(), cn = test_config();
    cn.encoder_noise_std = 2e-3;
    hyq_sim_t *clean = test_create(&c), *noisy = test_create(&cn);
    assert_non_null(clean); assert_non_null(noisy);
    hyq_sim_state_t sc, sn;
    double sum = 0.0, sum2 = 0.0;
    int n = 0;
    for (int k = 0; k < 500; ++k) {
        double tau[HYQ_SIM_JOINTS];
        for (int j = 0; j < HYQ_SIM_JOINTS; ++j) tau[j] = 10.0 * sin(0.1 * k + j);
        hyq_sim_set_torque(clean, tau);
        hyq_sim_set_torque(noisy, tau);
        hyq_sim_step_tick(clean);
        hyq_sim_step_tick(noisy);
        hyq_sim_read(clean, &sc);
        hyq_sim_read(noisy, &sn);
        assert_memory_equal(sc.qd, sn.qd, sizeof sc.qd);
        for (int j = 0; j < HYQ_SIM_JOINTS; ++j) {
            const double e = sn.q[j] - sc.q[j];
            sum += e;
            sum2 += e * e;
            ++n;
        }
    }
    const double mean = sum / n, sd = sqrt(sum2 / n - mean * mean);
    assert_true(fabs(mean) < 2e-4);
    assert_true(fabs(sd - 2e-3) < 0.15e-3);
    hyq_sim_destroy(clean); hyq_sim_destroy(noisy);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_config_same_bits),
        cmocka_unit_test(test_other_seed_other_noise),
        cmocka_unit_test(test_encoder_noise_spread),
    };
    return cmocka_run_group_tests_name("sim_determinism", tests, NULL, NULL);
}
