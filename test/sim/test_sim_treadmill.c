/*
 * test_sim_treadmill.c - with treadmill_speed > 0 the ground is a belt moving
 * toward -x: a robot standing on it under PD is carried backward at the belt
 * speed; without belt it stays where it is.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "sim_test_util.h"

/* Mean trunk x velocity over [2 s, 6 s] of PD standing. */
static double mean_vx(double belt, double *vy_out)
{
    world_options_t c = test_config();
    c.treadmill_speed = belt;
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    hyq_sim_state_t st;
    hyq_sim_read(s, &st);
    for (int k = 0; k < 500; ++k) test_pd_tick(s, q0, &st);
    const double x0 = st.trunk_pos[0], y0 = st.trunk_pos[1], t0 = st.t;
    for (int k = 0; k < 1000; ++k) {
        test_pd_tick(s, q0, &st);
        assert_true(test_state_finite(&st));
        assert_true(test_grf_sum(&st) > 0.9 * hyq_sim_total_mass(s) * 9.81);  /* still standing */
    }
    *vy_out = (st.trunk_pos[1] - y0) / (st.t - t0);
    const double vx = (st.trunk_pos[0] - x0) / (st.t - t0);
    /* The instantaneous velocity agrees with the displacement. */
    assert_near(st.trunk_vel[0], vx, 0.02);
    hyq_sim_destroy(s);
    return vx;
}

static void test_belt_carries_robot_backward(void **state)
{
    (void)state;
    double vy;
    const double vx = mean_vx(0.25, &vy);
    assert_near(vx, -0.25, 0.0125);     /* within 5 % of the belt */
    assert_near(vy, 0.0, 0.01);
}

static void test_no_belt_no_motion(void **state)
{
    (void)state;
    double vy;
    const double vx = mean_vx(0.0, &vy);
    assert_near(vx, 0.0, 0.005);
    assert_near(vy, 0.0, 0.005);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_belt_carries_robot_backward),
        cmocka_unit_test(test_no_belt_no_motion),
    };
    return cmocka_run_group_tests_name("sim_treadmill", tests, NULL, NULL);
}
