/*
 * test_sim_standing.c - the robot starts on its feet in the standing pose,
 * stands under a plain joint PD with its weight on the four feet, and responds
 * to an external trunk force.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "hyq_robot_params.h"
#include "hyq_timing.h"
#include "sim_test_util.h"

#define G 9.81

static void test_starts_standing_on_the_ground(void **state)
{
    (void)state;
    world_options_t c = test_config();
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    hyq_sim_state_t st;
    hyq_sim_read(s, &st);
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    for (int j = 0; j < HYQ_SIM_JOINTS; ++j) assert_near(st.q[j], q0[j], 1e-9);
    assert_near(st.t, 0.0, 0.0);
    /* Level trunk; every foot sphere (symmetric pose) touches z = 0. */
    for (int k = 0; k < 3; ++k) assert_near(st.trunk_rpy[k], 0.0, 1e-12);
    for (int l = 0; l < HYQ_SIM_FEET; ++l) {
        double p[3];
        hyq_sim_foot_pos(s, l, p);
        assert_near(p[2] - HYQ_FOOT_RADIUS, 0.0, 1e-6);
    }
    /* Independent chain: trunk height = foot depth below the HAA + radius. */
    const double L = HYQ_D0 + HYQ_L1 * cos(q0[1]) + HYQ_L2 * cos(q0[1] + q0[2]);
    assert_near(st.trunk_pos[2], cos(q0[0]) * L + HYQ_FOOT_RADIUS, 1e-5);
    /* Mass = sum of the URDF masses (generator tool reads the same file). */
    assert_near(hyq_sim_total_mass(s), HYQ_TOTAL_MASS, 1e-4);
    hyq_sim_destroy(s);
}

static void test_init_perturbation_is_seeded_and_bounded(void **state)
{
    (void)state;
    world_options_t c = test_config();
    c.init_perturb = 0.05;
    hyq_sim_t *a = test_create(&c), *b = test_create(&c);
    c.seed = 99;
    hyq_sim_t *d = test_create(&c);
    assert_non_null(a); assert_non_null(b); assert_non_null(d);
    hyq_sim_state_t sa, sb, sd;
    hyq_sim_read(a, &sa); hyq_sim_read(b, &sb); hyq_sim_read(d, &sd);
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    int moved = 0, differs = 0;
    for (int j = 0; j < HYQ_SIM_JOINTS; ++j) {
        assert_true(fabs(sa.q[j] - q0[j]) <= 0.05 + 1e-9);
        assert_near(sa.q[j], sb.q[j], 0.0);
        moved += fabs(sa.q[j] - q0[j]) > 1e-4;
        differs += sa.q[j] != sd.q[j];
    }
    assert_true(moved >= 10);
    assert_true(differs >= 10);
    /* The lowest foot sphere still just touches the ground, none is below it. */
    double lowest = 1e9;
    for (int l = 0; l < HYQ_SIM_FEET; ++l) {
        double p[3];
        hyq_sim_foot_pos(a, l, p);
        lowest = fmin(lowest, p[2] - HYQ_FOOT_RADIUS);
    }
    assert_near(lowest, 0.0, 1e-6);
    hyq_sim_destroy(a); hyq_sim_destroy(b); hyq_sim_destroy(d);
}

static void test_pd_stand_carries_the_weight(void **state)
{
    (void)state;
    world_options_t c = test_config();
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    const double weight = hyq_sim_total_mass(s) * G;
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    hyq_sim_state_t st;
    hyq_sim_read(s, &st);
    const double z0 = st.trunk_pos[2];
    const int settle = HYQ_S_TO_TICKS(2), hold = HYQ_S_TO_TICKS(2);   /* 2 s each */
    for (int k = 0; k < settle; ++k) {
        test_pd_tick(s, q0, &st);
        assert_true(test_state_finite(&st));
    }
    const double z_settled = st.trunk_pos[2];
    for (int k = 0; k < hold; ++k) {
        test_pd_tick(s, q0, &st);
        assert_true(test_state_finite(&st));
        assert_true(fabs(test_grf_sum(&st) - weight) < 0.02 * weight);
        for (int l = 0; l < HYQ_SIM_FEET; ++l) {
            assert_true(st.grf_true[l] > 0.15 * weight);   /* all four feet loaded */
            assert_near(st.grf[l], st.grf_true[l], 0.0);   /* no noise configured */
        }
    }
    /* The load split locates the centre of mass (statics: sum F_i p_i = W c);
     * docs/reference/hyq.md §3 derives (0.039, 0.015) m in the trunk frame from
     * the URDF.  This checks the fused masses and CoMs of the ODE bodies. */
    double cx = 0.0, cy = 0.0;
    for (int l = 0; l < HYQ_SIM_FEET; ++l) {
        double p[3];
        hyq_sim_foot_pos(s, l, p);
        cx += st.grf_true[l] * (p[0] - st.trunk_pos[0]) / test_grf_sum(&st);
        cy += st.grf_true[l] * (p[1] - st.trunk_pos[1]) / test_grf_sum(&st);
    }
    assert_near(cx, 0.039, 0.004);
    assert_near(cy, 0.015, 0.004);
    /* PD sag under the load, but no collapse and no drift. */
    assert_true(fabs(st.trunk_pos[2] - z0) < 0.05);
    assert_true(fabs(st.trunk_pos[2] - z_settled) < 0.005);
    assert_true(fabs(st.trunk_rpy[0]) < 0.05 && fabs(st.trunk_rpy[1]) < 0.05);
    assert_near(st.t, (settle + hold) * c.substeps * c.physics_dt, 1e-9);
    hyq_sim_destroy(s);
}

static void test_trunk_force_unloads_the_feet(void **state)
{
    (void)state;
    world_options_t c = test_config();
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    const double weight = hyq_sim_total_mass(s) * G;
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    hyq_sim_state_t st;
    hyq_sim_read(s, &st);
    for (int k = 0; k < 500; ++k) test_pd_tick(s, q0, &st);
    const double lift[3] = {0.0, 0.0, 0.4 * weight};
    hyq_sim_set_trunk_force(s, lift);
    for (int k = 0; k < 500; ++k) test_pd_tick(s, q0, &st);
    assert_true(fabs(test_grf_sum(&st) - 0.6 * weight) < 0.02 * weight);
    const double none[3] = {0.0, 0.0, 0.0};
    hyq_sim_set_trunk_force(s, none);
    for (int k = 0; k < 500; ++k) test_pd_tick(s, q0, &st);
    assert_true(fabs(test_grf_sum(&st) - weight) < 0.02 * weight);
    hyq_sim_destroy(s);
}

static void test_exact_solver_stands_too(void **state)
{
    (void)state;
    world_options_t c = test_config();
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    hyq_sim_set_solver(s, 1, 0);
    const double weight = hyq_sim_total_mass(s) * G;
    double q0[HYQ_SIM_JOINTS], p0[3], p1[3];
    hyq_sim_standing_pose(q0);
    hyq_sim_state_t st;
    hyq_sim_read(s, &st);
    for (int k = 0; k < 500; ++k) test_pd_tick(s, q0, &st);
    hyq_sim_foot_pos(s, 0, p0);
    for (int k = 0; k < 500; ++k) test_pd_tick(s, q0, &st);
    hyq_sim_foot_pos(s, 0, p1);
    assert_true(fabs(test_grf_sum(&st) - weight) < 0.02 * weight);
    /* The direct solver holds the foot still (no friction creep). */
    assert_true(hypot(p1[0] - p0[0], p1[1] - p0[1]) < 1e-4);
    hyq_sim_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_starts_standing_on_the_ground),
        cmocka_unit_test(test_init_perturbation_is_seeded_and_bounded),
        cmocka_unit_test(test_pd_stand_carries_the_weight),
        cmocka_unit_test(test_trunk_force_unloads_the_feet),
        cmocka_unit_test(test_exact_solver_stands_too),
    };
    return cmocka_run_group_tests_name("sim_standing", tests, NULL, NULL);
}
