/*
 * test_sim_treadmill.c - with treadmill_speed > 0 the ground is a belt moving
 * toward -x: a robot standing on it under PD is carried backward at the belt
 * speed; without belt it stays where it is.  The feet's slip ground truth
 * is measured against the surface under them (the belt), and sees a foot dragged
 * over the ground.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "sim_test_util.h"

/* The robot PD-standing for 2 s on a belt moving at `belt` m/s. */
static hyq_sim_t *stand_on_belt(double belt, double q0[HYQ_SIM_JOINTS], hyq_sim_state_t *st)
{
    world_options_t c = test_config();
    c.treadmill_speed = belt;
    hyq_sim_t *s = test_create_standing(&c, q0, st);
    assert_non_null(s);
    for (int k = 0; k < 500; ++k) test_pd_tick(s, q0, st);
    return s;
}

/* Mean trunk x velocity over [2 s, 6 s] of PD standing. */
static double mean_vx(double belt, double *vy_out)
{
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_state_t st;
    hyq_sim_t *s = stand_on_belt(belt, q0, &st);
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

/* Foot slip [m/s per foot in contact] over 2 s of PD standing after 2 s, with
 * f_push [N] along +x on the trunk in the second second; *stance_frac: the
 * share of that time the feet touched the ground. */
static double slip_speed(double belt, double f_push, double *stance_frac)
{
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_state_t st;
    hyq_sim_t *s = stand_on_belt(belt, q0, &st);
    double slip0 = 0, stance0 = 0, slip1 = 0, stance1 = 0;
    for (int l = 0; l < HYQ_SIM_FEET; ++l) { slip0 += st.foot_slip_m[l]; stance0 += st.foot_stance_s[l]; }
    const double t0 = st.t, f[3] = { f_push, 0, 0 }, zero[3] = { 0, 0, 0 };
    for (int k = 0; k < 500; ++k) {
        hyq_sim_set_trunk_force(s, k >= 250 ? f : zero);
        test_pd_tick(s, q0, &st);
    }
    for (int l = 0; l < HYQ_SIM_FEET; ++l) { slip1 += st.foot_slip_m[l]; stance1 += st.foot_stance_s[l]; }
    *stance_frac = (stance1 - stance0) / (HYQ_SIM_FEET * (st.t - t0));
    hyq_sim_destroy(s);
    return (slip1 - slip0) / (stance1 - stance0);
}

static void test_foot_slip_against_the_belt(void **state)
{
    (void)state;
    double frac;
    /* Standing feet carried by the belt at 0.25 m/s do not slip on it (the
     * solver's creep is ~1 mm/s)... */
    assert_true(slip_speed(0.25, 0.0, &frac) < 0.005);
    assert_near(frac, 1.0, 1e-9);
    assert_true(slip_speed(0.0, 0.0, &frac) < 0.005);
    /* ...while a push beyond the friction cone (mu 0.8 x 850 N) drags them. */
    assert_true(slip_speed(0.0, 1500.0, &frac) > 0.05);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_belt_carries_robot_backward),
        cmocka_unit_test(test_no_belt_no_motion),
        cmocka_unit_test(test_foot_slip_against_the_belt),
    };
    return cmocka_run_group_tests_name("sim_treadmill", tests, NULL, NULL);
}
