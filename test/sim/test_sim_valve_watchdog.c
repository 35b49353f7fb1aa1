/* The valve-node watchdog: no command for more than N ticks -> damping only. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "sim_test_util.h"

static void test_silence_beyond_the_limit_gives_damping(void **state)
{
    (void)state;
    world_options_t c = test_config();
    world_options_t d;
    world_options_rig(&d);
    c.valve_watchdog_ticks = d.valve_watchdog_ticks; /* the default, on */
    c.torque_bandwidth_hz = 0.0; /* ideal actuator: what the valves do shows at once */
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    hyq_sim_state_t st;
    double q_ref[HYQ_SIM_JOINTS], tau[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q_ref);
    hyq_sim_read(s, &st);
    for (int k = 0; k < 50; k++)
        test_pd_tick(s, q_ref, &st);
    /* a constant 30 N m on every HAA, then silence */
    for (int j = 0; j < HYQ_SIM_JOINTS; j++)
        tau[j] = (j % 3 == 0) ? 30.0 : 0.0;
    hyq_sim_set_torque(s, tau);
    hyq_sim_step_tick(s);
    for (int k = 1; k <= c.valve_watchdog_ticks; k++) {
        hyq_sim_step_tick(s);       /* no command: the valves hold the last one */
        hyq_sim_read(s, &st);
        assert_int_equal(st.valve_safe, 0);
        assert_near(st.tau_applied[0], 30.0, 1e-9);
    }
    hyq_sim_step_tick(s);           /* one tick beyond the limit */
    hyq_sim_read(s, &st);
    assert_int_equal(st.valve_safe, 1);
    assert_int_equal(st.valve_timeouts, 1);
    for (int j = 0; j < HYQ_SIM_JOINTS; j++) /* damping only: opposes the joint speed, small */
        assert_true(fabs(st.tau_applied[j]) <= c.valve_safe_kd * fabs(st.qd[j]) + 1e-6 + 5.0);
    assert_true(fabs(st.tau_applied[0]) < 30.0);
    hyq_sim_set_torque(s, tau);     /* a valid command clears it */
    hyq_sim_step_tick(s);
    hyq_sim_read(s, &st);
    assert_int_equal(st.valve_safe, 0);
    assert_near(st.tau_applied[0], 30.0, 1e-9);
    hyq_sim_destroy(s);
}

static void test_watchdog_off_holds_the_last_command(void **state)
{
    (void)state;
    world_options_t c = test_config();
    c.valve_watchdog_ticks = 0;
    c.torque_bandwidth_hz = 0.0;
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    double tau[HYQ_SIM_JOINTS] = { 10.0 };
    hyq_sim_set_torque(s, tau);
    hyq_sim_state_t st;
    for (int k = 0; k < 50; k++)
        hyq_sim_step_tick(s);
    hyq_sim_read(s, &st);
    assert_int_equal(st.valve_safe, 0);
    assert_near(st.tau_applied[0], 10.0, 1e-9);
    hyq_sim_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_silence_beyond_the_limit_gives_damping),
        cmocka_unit_test(test_watchdog_off_holds_the_last_command),
    };
    return cmocka_run_group_tests_name("sim_valve_watchdog", tests, NULL, NULL);
}
