/*
 * test_sim_sensor_models.c - the simulator's sensor models of the realism
 * factors (docs/realism.md): joint-torque sensors and the IMU's noise and
 * bias.  Off, they read the exact values; on, they have the configured
 * statistics and do not disturb the other sensors' noise; and the firmware's
 * GRF estimate from the measured torques reads the simulated foot forces.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <string.h>
#include <cmocka.h>

#include "grf_estimate.h"
#include "sim_test_util.h"

#define TICKS 1500

typedef struct { double sum, sq; int n; } stat_t;
static void add(stat_t *s, double x) { s->sum += x; s->sq += x * x; s->n++; }
static double mean(const stat_t *s) { return s->sum / s->n; }
static double sd(const stat_t *s) { const double m = mean(s); return sqrt(s->sq / s->n - m * m); }

static void test_off_the_sensors_read_the_exact_values(void **state)
{
    (void)state;
    world_options_t c = test_config();
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_state_t st;
    hyq_sim_t *s = test_create_standing(&c, q0, &st);
    assert_non_null(s);
    for (int k = 0; k < 250; ++k) {
        test_pd_tick(s, q0, &st);
        assert_memory_equal(st.tau_meas, st.tau_applied, sizeof st.tau_meas);
        assert_memory_equal(st.imu_rpy, st.trunk_rpy, sizeof st.imu_rpy);
        assert_memory_equal(st.imu_omega, st.trunk_omega, sizeof st.imu_omega);
    }
    hyq_sim_destroy(s);
}

static void test_torque_noise_has_its_std_and_its_own_stream(void **state)
{
    (void)state;
    world_options_t c = test_config();
    c.grf_noise_std = 5.0;
    hyq_sim_t *plain = test_create(&c);
    c.torque_noise_std = 2.0;
    hyq_sim_t *noisy = test_create(&c);
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    stat_t e = { 0 };
    hyq_sim_state_t a, b;
    hyq_sim_read(plain, &a);
    hyq_sim_read(noisy, &b);
    for (int k = 0; k < TICKS; ++k) {
        test_pd_tick(plain, q0, &a);
        test_pd_tick(noisy, q0, &b);
        /* the torque noise changes neither the physics nor the load-cell noise */
        assert_memory_equal(a.grf, b.grf, sizeof a.grf);
        assert_memory_equal(a.q, b.q, sizeof a.q);
        for (int j = 0; j < HYQ_SIM_JOINTS; ++j) add(&e, b.tau_meas[j] - b.tau_applied[j]);
    }
    assert_near(mean(&e), 0.0, 0.05);
    assert_near(sd(&e), 2.0, 0.1);
    hyq_sim_destroy(plain);
    hyq_sim_destroy(noisy);
}

/* Attitude = truth + a bias drawn once per trial + white noise; the same for
 * the rate.  Two seeds: two IMUs. */
static void test_imu_has_a_per_trial_bias_and_white_noise(void **state)
{
    (void)state;
    world_options_t c = test_config();
    c.imu_att_noise_std = 0.002;
    c.imu_att_bias_std = 0.01;
    c.imu_rate_noise_std = 0.006;
    c.imu_rate_bias_std = 0.004;
    double bias[2][3];
    for (int seed = 0; seed < 2; ++seed) {
        c.seed = 11u + (uint64_t)seed;
        hyq_sim_t *s = test_create(&c);
        double q0[HYQ_SIM_JOINTS];
        hyq_sim_standing_pose(q0);
        stat_t att[3] = { { 0 } }, rate[3] = { { 0 } };
        hyq_sim_state_t st;
        hyq_sim_read(s, &st);
        for (int k = 0; k < TICKS; ++k) {
            test_pd_tick(s, q0, &st);
            for (int a = 0; a < 3; ++a) {
                add(&att[a], st.imu_rpy[a] - st.trunk_rpy[a]);
                add(&rate[a], st.imu_omega[a] - st.trunk_omega[a]);
            }
        }
        for (int a = 0; a < 3; ++a) {
            bias[seed][a] = mean(&att[a]);
            assert_near(sd(&att[a]), 0.002, 0.0002);
            assert_near(sd(&rate[a]), 0.006, 0.0006);
            assert_true(fabs(mean(&att[a])) < 5 * 0.01);
            assert_true(fabs(mean(&rate[a])) < 5 * 0.004);
        }
        hyq_sim_destroy(s);
    }
    int differ = 0;
    for (int a = 0; a < 3; ++a) differ += fabs(bias[0][a] - bias[1][a]) > 0.001;
    assert_true(differ >= 2);
}

/* The firmware's -(J^T)^-1 tau on the simulated torque sensors of a robot
 * standing under a joint PD: within 20 N of the simulated foot forces (the
 * estimate neglects the legs' own weight: 6.4 kg a leg). */
static void test_grf_estimate_reads_the_simulated_foot_forces(void **state)
{
    (void)state;
    world_options_t c = test_config();
    hyq_sim_t *s = test_create(&c);
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    hyq_sim_state_t st;
    hyq_sim_read(s, &st);
    for (int k = 0; k < 500; ++k) test_pd_tick(s, q0, &st);
    float q[HYQ_SIM_JOINTS], tau[HYQ_SIM_JOINTS], fz[HYQ_SIM_FEET];
    for (int j = 0; j < HYQ_SIM_JOINTS; ++j) { q[j] = (float)st.q[j]; tau[j] = (float)st.tau_meas[j]; }
    grf_from_torque(q, tau, (float)st.trunk_rpy[0], (float)st.trunk_rpy[1], fz);
    double sum = 0.0;
    for (int l = 0; l < HYQ_SIM_FEET; ++l) {
        print_message("foot %d: estimate %.1f N, simulated %.1f N\n", l, (double)fz[l], st.grf_true[l]);
        assert_near(fz[l], st.grf_true[l], 20.0);
        sum += fz[l];
    }
    assert_true(sum > 0.8 * hyq_sim_total_mass(s) * 9.81);
    hyq_sim_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_off_the_sensors_read_the_exact_values),
        cmocka_unit_test(test_torque_noise_has_its_std_and_its_own_stream),
        cmocka_unit_test(test_imu_has_a_per_trial_bias_and_white_noise),
        cmocka_unit_test(test_grf_estimate_reads_the_simulated_foot_forces),
    };
    return cmocka_run_group_tests_name("sim_sensor_models", tests, NULL, NULL);
}
