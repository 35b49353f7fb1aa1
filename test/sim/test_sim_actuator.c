/*
 * test_sim_actuator.c - the hydraulic actuator model: first-order torque lag
 * (time constant T = 1/(2 pi f)), saturation at the URDF effort, the ideal
 * source for f <= 0, and the URDF velocity limit.
 * Rig: trunk welded in the air, legs free, so torques only swing the legs.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "hyq_robot_params.h"
#include "sim_test_util.h"

static const double kEffort[HYQ_SIM_JOINTS] = HYQ_JOINT_EFFORT_INIT;
static const double kVelocity[HYQ_SIM_JOINTS] = HYQ_JOINT_VELOCITY_INIT;

static hyq_sim_t *rig(world_options_t *c)
{
    hyq_sim_t *s = test_create(c);
    if (!s) return NULL;
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    const double pos[3] = {0.0, 0.0, 1.5}, rpy[3] = {0.0, 0.0, 0.0};
    hyq_sim_set_pose(s, pos, rpy, q0);
    hyq_sim_fix_trunk(s, 1);
    return s;
}

static void test_step_response_time_constant(void **state)
{
    (void)state;
    world_options_t c = test_config();
    c.substeps = 1;                        /* read after every physics step */
    c.velocity_limits = 0;
    hyq_sim_t *s = rig(&c);
    assert_non_null(s);
    const double T = 1.0 / (2.0 * M_PI * c.torque_bandwidth_hz);
    const double step = 20.0;
    double tau[HYQ_SIM_JOINTS] = {0};
    tau[HYQ_SIM_JOINTS - 1] = step;        /* RH KFE */
    hyq_sim_set_torque(s, tau);
    hyq_sim_state_t st;
    double t_63 = -1.0;
    for (int k = 0; k < 40; ++k) {
        hyq_sim_step_tick(s);
        hyq_sim_read(s, &st);
        /* Exact first-order response to a step held from t = 0. */
        assert_near(st.tau_applied[HYQ_SIM_JOINTS - 1], step * (1.0 - exp(-st.t / T)), 1e-9);
        assert_near(st.tau_applied[0], 0.0, 0.0);
        if (t_63 < 0.0 && st.tau_applied[HYQ_SIM_JOINTS - 1] >= (1.0 - exp(-1.0)) * step) t_63 = st.t;
    }
    /* Reaches 1 - 1/e of the step at T, within one step of the lag model. */
    assert_true(t_63 >= T && t_63 < T + c.physics_dt + 1e-12);
    hyq_sim_destroy(s);

    /* At the default 250 Hz tick: after the first tick (4 ms ~ T) about 63 %. */
    world_options_t c4 = test_config();
    c4.velocity_limits = 0;
    s = rig(&c4);
    assert_non_null(s);
    hyq_sim_set_torque(s, tau);
    hyq_sim_step_tick(s);
    hyq_sim_read(s, &st);
    const double frac = st.tau_applied[HYQ_SIM_JOINTS - 1] / step;
    assert_true(fabs(frac - (1.0 - exp(-1.0))) < 0.01);
    hyq_sim_destroy(s);
}

static void test_saturates_at_urdf_effort(void **state)
{
    (void)state;
    world_options_t c = test_config();
    c.velocity_limits = 0;
    hyq_sim_t *s = rig(&c);
    assert_non_null(s);
    double tau[HYQ_SIM_JOINTS] = {0};
    tau[1] = 1000.0;
    tau[4] = -1000.0;
    tau[7] = 149.0;
    hyq_sim_set_torque(s, tau);
    hyq_sim_state_t st;
    for (int k = 0; k < 25; ++k) {       /* 100 ms = 25 T */
        hyq_sim_step_tick(s);
        hyq_sim_read(s, &st);
        for (int j = 0; j < HYQ_SIM_JOINTS; ++j) assert_true(fabs(st.tau_applied[j]) <= kEffort[j]);
    }
    assert_near(kEffort[1], 150.0, 0.0);
    assert_near(st.tau_applied[1], kEffort[1], 0.0);
    assert_near(st.tau_applied[4], -kEffort[4], 0.0);
    assert_near(st.tau_applied[7], 149.0, 1e-6);
    hyq_sim_destroy(s);
}

static void test_ideal_source_without_bandwidth(void **state)
{
    (void)state;
    world_options_t c = test_config();
    c.torque_bandwidth_hz = 0.0;
    c.velocity_limits = 0;
    hyq_sim_t *s = rig(&c);
    assert_non_null(s);
    double tau[HYQ_SIM_JOINTS];
    for (int j = 0; j < HYQ_SIM_JOINTS; ++j) tau[j] = 10.0 * (j - 6);
    hyq_sim_set_torque(s, tau);
    hyq_sim_step_tick(s);
    hyq_sim_state_t st;
    hyq_sim_read(s, &st);
    for (int j = 0; j < HYQ_SIM_JOINTS; ++j) assert_near(st.tau_applied[j], tau[j], 0.0);
    hyq_sim_destroy(s);
}

/* Full torque abducting LF HAA: its 1 rad of travel is enough to pass 12 rad/s. */
static double peak_haa_speed(int velocity_limits)
{
    world_options_t c = test_config();
    c.velocity_limits = velocity_limits;
    c.substeps = 1;
    hyq_sim_t *s = rig(&c);
    assert_non_null(s);
    double tau[HYQ_SIM_JOINTS] = {0};
    tau[0] = -150.0;
    hyq_sim_set_torque(s, tau);
    hyq_sim_state_t st;
    double peak = 0.0;
    for (int k = 0; k < 300; ++k) {
        hyq_sim_step_tick(s);
        hyq_sim_read(s, &st);
        peak = fmax(peak, fabs(st.qd[0]));
    }
    hyq_sim_destroy(s);
    return peak;
}

static void test_velocity_limit(void **state)
{
    (void)state;
    const double dt = test_config().physics_dt;
    const double free_peak = peak_haa_speed(0), limited_peak = peak_haa_speed(1);
    assert_true(free_peak > 1.2 * kVelocity[0]);
    /* Limited: the torque is cut once the limit is passed, so the overshoot is
     * what one physics step of full torque (plus the swinging shank) adds:
     * ~0.6 rad/s per ms of step (0.6 measured at 1 ms); bound 1 rad/s per ms. */
    assert_true(limited_peak < kVelocity[0] + 1.0e3 * dt);
    assert_true(limited_peak > 0.95 * kVelocity[0]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_step_response_time_constant),
        cmocka_unit_test(test_saturates_at_urdf_effort),
        cmocka_unit_test(test_ideal_source_without_bandwidth),
        cmocka_unit_test(test_velocity_limit),
    };
    return cmocka_run_group_tests_name("sim_actuator", tests, NULL, NULL);
}
