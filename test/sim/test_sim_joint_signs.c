/*
 * test_sim_joint_signs.c - the simulated joints follow the URDF conventions:
 * foot positions of the ODE bodies agree with an independent closed-form chain
 * (docs/reference/hyq.md §5, geometry from the generated URDF header), both when
 * posed kinematically and after the physics moved the legs; positive HFE
 * swings the foot backward, positive HAA moves it to the midline, the front
 * knee lives at negative angles.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>

#include "hyq_robot_params.h"
#include "sim_test_util.h"

static const double kHip[4][3] = HYQ_HIP_OFFSET_INIT;
static const double kSide[4] = HYQ_LEG_SIDE_INIT;
static const double kLower[HYQ_SIM_JOINTS] = HYQ_JOINT_LOWER_INIT;
static const double kUpper[HYQ_SIM_JOINTS] = HYQ_JOINT_UPPER_INIT;

/* Foot centre in the trunk frame, closed form. */
static void chain_fk(int leg, const double *q, double p[3])
{
    const double A = HYQ_L1 * sin(q[1]) + HYQ_L2 * sin(q[1] + q[2]);
    const double B = HYQ_L1 * cos(q[1]) + HYQ_L2 * cos(q[1] + q[2]);
    const double L = HYQ_D0 + B;
    p[0] = kHip[leg][0] - A;
    p[1] = kHip[leg][1] - kSide[leg] * sin(q[0]) * L;
    p[2] = kHip[leg][2] - cos(q[0]) * L;
}

/* World point into the trunk frame given the trunk state (ZYX Euler). */
static void world_to_trunk(const hyq_sim_state_t *st, const double w[3], double b[3])
{
    const double cr = cos(st->trunk_rpy[0]), sr = sin(st->trunk_rpy[0]);
    const double cp = cos(st->trunk_rpy[1]), sp = sin(st->trunk_rpy[1]);
    const double cy = cos(st->trunk_rpy[2]), sy = sin(st->trunk_rpy[2]);
    const double R[3][3] = {{cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr},
                            {sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr},
                            {-sp, cp * sr, cp * cr}};
    double d[3];
    for (int k = 0; k < 3; ++k) d[k] = w[k] - st->trunk_pos[k];
    for (int r = 0; r < 3; ++r) b[r] = R[0][r] * d[0] + R[1][r] * d[1] + R[2][r] * d[2];
}

static void foot_in_trunk(const hyq_sim_t *s, const hyq_sim_state_t *st, int leg, double b[3])
{
    double w[3];
    hyq_sim_foot_pos(s, leg, w);
    world_to_trunk(st, w, b);
}

static void test_posed_feet_match_chain(void **state)
{
    (void)state;
    world_options_t c = test_config();
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    const double pos[3] = {0.3, -0.2, 1.1}, rpy[3] = {0.15, -0.25, 0.6};
    double q[HYQ_SIM_JOINTS];
    for (int trial = 0; trial < 6; ++trial) {
        /* Spread over the joint ranges (KFE 0 included: outside its limits, still a pose). */
        for (int j = 0; j < HYQ_SIM_JOINTS; ++j) {
            const double u = 0.5 + 0.45 * sin(1.7 * trial + 0.9 * j);
            q[j] = trial == 0 ? 0.0 : kLower[j] + u * (kUpper[j] - kLower[j]);
        }
        hyq_sim_set_pose(s, pos, rpy, q);
        hyq_sim_state_t st;
        hyq_sim_read(s, &st);
        for (int k = 0; k < 3; ++k) {
            assert_near(st.trunk_pos[k], pos[k], 1e-9);
            assert_near(st.trunk_rpy[k], rpy[k], 1e-9);
        }
        for (int j = 0; j < HYQ_SIM_JOINTS; ++j) assert_near(st.q[j], q[j], 1e-9);
        for (int leg = 0; leg < 4; ++leg) {
            double want[3], got[3];
            chain_fk(leg, &q[3 * leg], want);
            foot_in_trunk(s, &st, leg, got);
            for (int k = 0; k < 3; ++k) assert_near(got[k], want[k], 1e-6);
        }
    }
    hyq_sim_destroy(s);
}

static void test_standing_pose_check_values(void **state)
{
    (void)state;
    world_options_t c = test_config();
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    hyq_sim_state_t st;
    hyq_sim_read(s, &st);
    /* docs/reference/hyq.md §5: foot at (+-0.3708, +-0.3241, -0.5775). */
    for (int leg = 0; leg < 4; ++leg) {
        double p[3];
        foot_in_trunk(s, &st, leg, p);
        assert_near(p[0], leg < 2 ? 0.3708 : -0.3708, 1e-4);
        assert_near(p[1], (leg % 2 == 0) ? 0.3241 : -0.3241, 1e-4);
        assert_near(p[2], -0.5775, 1e-4);
    }
    hyq_sim_destroy(s);
}

/* Trunk welded high up; PD holds q_ref for 1.5 s; returns the settled state. */
static hyq_sim_t *hold_in_air(const double q_ref[HYQ_SIM_JOINTS], hyq_sim_state_t *st)
{
    world_options_t c = test_config();
    hyq_sim_t *s = test_create(&c);
    assert_non_null(s);
    double q0[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q0);
    const double pos[3] = {0.0, 0.0, 1.5}, rpy[3] = {0.0, 0.0, 0.0};
    hyq_sim_set_pose(s, pos, rpy, q0);
    hyq_sim_fix_trunk(s, 1);
    hyq_sim_read(s, st);
    for (int k = 0; k < 375; ++k) test_pd_tick(s, q_ref, st);
    return s;
}

static void test_physics_moves_legs_as_the_chain_says(void **state)
{
    (void)state;
    double q[HYQ_SIM_JOINTS];
    hyq_sim_standing_pose(q);
    hyq_sim_state_t st;
    hyq_sim_t *s = hold_in_air(q, &st);
    double base[4][3];
    for (int leg = 0; leg < 4; ++leg) {
        /* The ODE hinge angle and the ODE body geometry tell the same story. */
        double want[3];
        chain_fk(leg, &st.q[3 * leg], want);
        foot_in_trunk(s, &st, leg, base[leg]);
        for (int k = 0; k < 3; ++k) assert_near(base[leg][k], want[k], 1e-3);
        for (int j = 0; j < 3; ++j) assert_near(st.q[3 * leg + j], q[3 * leg + j], 0.05);
    }
    hyq_sim_destroy(s);

    /* +0.2 rad on every HFE: feet swing backward (-x). */
    double q_hfe[HYQ_SIM_JOINTS], q_haa[HYQ_SIM_JOINTS];
    for (int j = 0; j < HYQ_SIM_JOINTS; ++j) q_hfe[j] = q_haa[j] = q[j];
    for (int leg = 0; leg < 4; ++leg) {
        q_hfe[3 * leg + 1] += 0.2;
        q_haa[3 * leg + 0] += 0.2;
    }
    s = hold_in_air(q_hfe, &st);
    for (int leg = 0; leg < 4; ++leg) {
        double p[3];
        foot_in_trunk(s, &st, leg, p);
        assert_true(p[0] < base[leg][0] - 0.05);
    }
    hyq_sim_destroy(s);
    /* +0.2 rad on every HAA: feet toward the midline (|y| shrinks). */
    s = hold_in_air(q_haa, &st);
    for (int leg = 0; leg < 4; ++leg) {
        double p[3];
        foot_in_trunk(s, &st, leg, p);
        assert_true(fabs(p[1]) < fabs(base[leg][1]) - 0.05);
    }
    hyq_sim_destroy(s);
}

static void test_front_knee_limits_are_negative(void **state)
{
    (void)state;
    assert_true(kUpper[2] < 0.0 && kUpper[5] < 0.0);     /* front KFE, from the URDF */
    assert_true(kLower[8] > 0.0 && kLower[11] > 0.0);    /* hind KFE */
    for (int dir = -1; dir <= 1; dir += 2) {
        world_options_t c = test_config();
        hyq_sim_t *s = test_create(&c);
        assert_non_null(s);
        double q0[HYQ_SIM_JOINTS];
        hyq_sim_standing_pose(q0);
        const double pos[3] = {0.0, 0.0, 1.5}, rpy[3] = {0.0, 0.0, 0.0};
        hyq_sim_set_pose(s, pos, rpy, q0);
        hyq_sim_fix_trunk(s, 1);
        hyq_sim_state_t st;
        hyq_sim_read(s, &st);
        for (int k = 0; k < 375; ++k) {
            double tau[HYQ_SIM_JOINTS];
            test_pd(&st, q0, tau);
            tau[2] = 30.0 * dir;                      /* LF KFE pushed into a stop */
            hyq_sim_set_torque(s, tau);
            hyq_sim_step_tick(s);
            hyq_sim_read(s, &st);
        }
        /* The stop holds the knee at the URDF limit (soft stop: small give). */
        assert_near(st.q[2], dir > 0 ? kUpper[2] : kLower[2], 0.02);
        hyq_sim_destroy(s);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_posed_feet_match_chain),
        cmocka_unit_test(test_standing_pose_check_values),
        cmocka_unit_test(test_physics_moves_legs_as_the_chain_says),
        cmocka_unit_test(test_front_knee_limits_are_negative),
    };
    return cmocka_run_group_tests_name("sim_joint_signs", tests, NULL, NULL);
}
