/*
 * test_state_estimate.c - the robot's own estimates of the realism factors:
 * vertical GRF from joint torques (firmware/grf_estimate.c) and the trunk's
 * height and vertical speed from leg odometry (firmware/leg_odometry.c),
 * checked on exact configurations built with the kinematics.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "grf_estimate.h"
#include "hyq_robot_params.h"
#include "hyq_timing.h"
#include "leg_kinematics.h"
#include "leg_odometry.h"
#include "linalg_small.h"
#include "standing_pose.h"
#include "trunk_ctrl.h"

static const uint8_t ALL4[HYQ_NUM_LEGS] = { 1, 1, 1, 1 };

/* Joint torques that hold ground forces f_h (horizontal frame) on the feet of
 * a trunk tilted by roll, pitch: tau = -J^T R_hb^T f_h (as trunk_ctrl.c). */
static void torques_for(const float q[HYQ_NUM_JOINTS], float roll, float pitch,
                        const float f_h[HYQ_NUM_LEGS][3], float tau[HYQ_NUM_JOINTS])
{
    float R[3][3];
    rot_from_rpy(roll, pitch, 0.0f, R);
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        float J[3][3], f_b[3];
        mat3_tmul_vec(R, f_h[leg], f_b);
        leg_jacobian(leg, &q[HYQ_JIDX(leg, 0)], J);
        for (int j = 0; j < 3; ++j)
            tau[HYQ_JIDX(leg, j)] = -(J[0][j] * f_b[0] + J[1][j] * f_b[1] + J[2][j] * f_b[2]);
    }
}

static void test_grf_from_torque_inverts_the_static_map(void **state)
{
    (void)state;
    const float q[HYQ_NUM_JOINTS] = HYQ_STANDING_POSE_INIT;
    const float f_h[HYQ_NUM_LEGS][3] = { { 10, -5, 245 }, { -20, 8, 226 }, { 0, 30, 200 }, { 5, 5, -40 } };
    const float tilts[3][2] = { { 0.0f, 0.0f }, { 0.05f, -0.03f }, { -0.2f, 0.15f } };
    for (int c = 0; c < 3; ++c) {
        float tau[HYQ_NUM_JOINTS], fz[HYQ_NUM_LEGS];
        torques_for(q, tilts[c][0], tilts[c][1], f_h, tau);
        grf_from_torque(q, tau, tilts[c][0], tilts[c][1], fz);
        for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg)
            assert_float_equal(fz[leg], f_h[leg][2], 1e-2f);   /* negative forces pass too, as raw estimates do */
    }
}

/* On the trunk controller's own standing torques the estimate reads its forces. */
static void test_grf_from_trunk_controller_torques(void **state)
{
    (void)state;
    trunk_params_t p;
    trunk_params_default(&p);
    trunk_ctrl_t t;
    trunk_ctrl_init(&t, &p, HYQ_TICK_S_F);
    hyq_sensors_t s;
    memset(&s, 0, sizeof s);
    const float q[HYQ_NUM_JOINTS] = HYQ_STANDING_POSE_INIT;
    memcpy(s.q, q, sizeof q);
    s.trunk_z = p.z_des;
    float tau[HYQ_NUM_JOINTS], fz[HYQ_NUM_LEGS], sum = 0.0f;
    for (int k = 0; k < 20; ++k) trunk_ctrl_step(&t, &s, ALL4, tau);
    grf_from_torque(q, tau, 0.0f, 0.0f, fz);
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        assert_float_equal(fz[leg], t.f_foot[leg][2], 0.05f);
        sum += fz[leg];
    }
    assert_float_equal(sum, p.mass * p.g, 1.0f);
}

/* Joints of a trunk at height H, tilted (roll, pitch, yaw), its feet on flat
 * ground under the standing footholds (sphere centres one radius up); and the
 * joint speeds for trunk velocity v and trunk-axes rate w with the feet still. */
static void stand_at(float H, const float rpy[3], const float v[3], const float w[3], hyq_sensors_t *s)
{
    memset(s, 0, sizeof *s);
    float R[3][3];
    rot_from_rpy(rpy[0], rpy[1], rpy[2], R);
    for (int k = 0; k < 3; ++k) { s->trunk_rpy[k] = rpy[k]; s->trunk_omega[k] = w[k]; }
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        float q0[3], p0[3], fw[3], p[3], q[3];
        hyq_standing_leg(leg, q0);
        leg_fk(leg, q0, p0);
        /* world foothold: below the standing foot of a level trunk with yaw applied */
        const float lvl[3] = { p0[0], p0[1], 0.0f };
        float yaw_R[3][3];
        rot_from_rpy(0.0f, 0.0f, rpy[2], yaw_R);
        mat3_mul_vec(yaw_R, lvl, fw);
        fw[2] = HYQ_FOOT_RADIUS - H;            /* relative to the trunk origin */
        mat3_tmul_vec(R, fw, p);                /* trunk axes */
        assert_int_equal(leg_ik(leg, p, q), LEG_IK_OK);
        for (int j = 0; j < 3; ++j) s->q[HYQ_JIDX(leg, j)] = q[j];
        /* foot fixed in the world: pdot = -w x p - R^T v */
        float Rtv[3], pd[3];
        mat3_tmul_vec(R, v, Rtv);
        const float wxp[3] = { w[1] * p[2] - w[2] * p[1], w[2] * p[0] - w[0] * p[2], w[0] * p[1] - w[1] * p[0] };
        for (int k = 0; k < 3; ++k) pd[k] = -wxp[k] - Rtv[k];
        assert_int_equal(leg_ik_vel(leg, q, pd, &s->qd[HYQ_JIDX(leg, 0)]), 0);
    }
}

static void test_odometry_reads_height_and_vertical_speed(void **state)
{
    (void)state;
    const float rpys[3][3] = { { 0, 0, 0 }, { 0.04f, -0.03f, 0.7f }, { -0.1f, 0.08f, -2.0f } };
    const float v[3] = { 0.3f, -0.1f, 0.12f }, w[3] = { 0.2f, -0.3f, 0.5f };
    for (int c = 0; c < 3; ++c) {
        hyq_sensors_t s;
        stand_at(0.57f, rpys[c], v, w, &s);
        leg_odometry_t o;
        leg_odometry_init(&o, 0.6f);
        leg_odometry_step(&o, &s, ALL4);
        assert_true(o.valid);
        assert_float_equal(o.z, 0.57f, 1e-4f);
        assert_float_equal(o.zd, v[2], 2e-3f);
    }
}

/* The estimate uses the flags it is given: a lifted foot counted as a support
 * pulls the height down by a quarter of its lift; counted as swing, it does not. */
static void test_odometry_is_corrupted_by_a_wrong_stance_flag(void **state)
{
    (void)state;
    const float zero[3] = { 0, 0, 0 };
    hyq_sensors_t s;
    stand_at(0.59f, zero, zero, zero, &s);
    float p[3], q[3];
    leg_fk(HYQ_LF, &s.q[0], p);
    p[2] += 0.08f;                                  /* LF in swing, 8 cm up */
    assert_int_equal(leg_ik(HYQ_LF, p, q), LEG_IK_OK);
    memcpy(&s.q[0], q, sizeof q);
    leg_odometry_t o;
    leg_odometry_init(&o, 0.6f);
    const uint8_t right[HYQ_NUM_LEGS] = { 0, 1, 1, 1 };
    leg_odometry_step(&o, &s, right);
    assert_float_equal(o.z, 0.59f, 1e-4f);
    leg_odometry_step(&o, &s, ALL4);                /* a wrong flag: LF "in stance" */
    assert_float_equal(o.z, 0.59f - 0.02f, 1e-4f);
    const uint8_t none[HYQ_NUM_LEGS] = { 0, 0, 0, 0 };
    leg_odometry_step(&o, &s, none);                /* no support: the estimate is held */
    assert_float_equal(o.z, 0.59f - 0.02f, 0.0f);
    assert_float_equal(o.zd, 0.0f, 0.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_grf_from_torque_inverts_the_static_map),
        cmocka_unit_test(test_grf_from_trunk_controller_torques),
        cmocka_unit_test(test_odometry_reads_height_and_vertical_speed),
        cmocka_unit_test(test_odometry_is_corrupted_by_a_wrong_stance_flag),
    };
    return cmocka_run_group_tests_name("state_estimate", tests, NULL, NULL);
}
