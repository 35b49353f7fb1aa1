/*
 * test_leg_kinematics.c - closed-form FK / Jacobian / IK of firmware/leg_kinematics.c
 * against the check values of docs/reference/hyq.md §5, finite
 * differences, IK round trips inside the URDF limits and velocity IK vs J.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <cmocka.h>

#include "hyq_robot_params.h"
#include "leg_kinematics.h"
#include "standing_pose.h"

static const float k_lower[HYQ_NUM_JOINTS] = HYQ_JOINT_LOWER_INIT;
static const float k_upper[HYQ_NUM_JOINTS] = HYQ_JOINT_UPPER_INIT;

/* Deterministic uniform numbers in [0, 1) (xorshift32), no libc state. */
static float uniform(uint32_t *s)
{
    *s ^= *s << 13; *s ^= *s >> 17; *s ^= *s << 5;
    return (float)(*s >> 8) / 16777216.0f;
}

static void random_q(uint32_t *seed, int leg, float margin, float q[3])
{
    for (int j = 0; j < 3; ++j) {
        const float lo = k_lower[HYQ_JIDX(leg, j)] + margin, hi = k_upper[HYQ_JIDX(leg, j)] - margin;
        q[j] = lo + (hi - lo) * uniform(seed);
    }
}

/* L = d0 + l1 cos q1 + l2 cos(q1 + q2): foot distance below the HAA axis. */
static float leg_plane_reach(const float q[3])
{
    return HYQ_D0 + HYQ_L1 * cosf(q[1]) + HYQ_L2 * cosf(q[1] + q[2]);
}

static void test_standing_pose_check_values(void **state)
{
    (void)state;
    /* docs/reference/hyq.md §5: standing pose -> foot (+-0.3708, +-0.3241, -0.5775). */
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        float q[3], p[3];
        hyq_standing_leg(leg, q);
        leg_fk(leg, q, p);
        const float sx = (leg == HYQ_LF || leg == HYQ_RF) ? 1.0f : -1.0f;
        const float sy = (leg == HYQ_LF || leg == HYQ_LH) ? 1.0f : -1.0f;
        assert_float_equal(p[0], sx * 0.3708f, 1e-4f);
        assert_float_equal(p[1], sy * 0.3241f, 1e-4f);
        assert_float_equal(p[2], -0.5775f, 1e-4f);
    }
}

static void test_other_check_values(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        const float sx = (leg == HYQ_LF || leg == HYQ_RF) ? 1.0f : -1.0f;
        const float sy = (leg == HYQ_LF || leg == HYQ_LH) ? 1.0f : -1.0f;
        float q[3], p[3];
        hyq_standing_leg(leg, q);
        q[0] = 0.0f;                          /* "straight standing" */
        leg_fk(leg, q, p);
        assert_float_equal(p[0], sx * 0.3708f, 1e-4f);
        assert_float_equal(p[1], sy * 0.207f, 1e-5f);
        assert_float_equal(p[2], -0.5893f, 1e-4f);
        const float zero[3] = { 0.0f, 0.0f, 0.0f };
        leg_fk(leg, zero, p);                 /* hanging straight down */
        assert_float_equal(p[0], sx * 0.3735f, 1e-6f);
        assert_float_equal(p[1], sy * 0.207f, 1e-6f);
        assert_float_equal(p[2], -0.776f, 1e-6f);
        float h[3];
        leg_hip_offset(leg, h);
        assert_float_equal(h[0], sx * 0.3735f, 1e-6f);
        assert_float_equal(h[1], sy * 0.207f, 1e-6f);
        assert_float_equal(h[2], 0.0f, 1e-6f);
    }
}

static void test_sign_conventions(void **state)
{
    (void)state;
    /* docs/reference/hyq.md §1: HAA > 0 moves the foot toward the midline; HFE > 0 swings it backward. */
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        float q[3], p0[3], p1[3];
        hyq_standing_leg(leg, q);
        leg_fk(leg, q, p0);
        q[0] += 0.1f;
        leg_fk(leg, q, p1);
        assert_true(fabsf(p1[1]) < fabsf(p0[1]));
        q[0] -= 0.1f;
        q[1] += 0.1f;
        leg_fk(leg, q, p1);
        assert_true(p1[0] < p0[0]);
    }
}

static void test_jacobian_matches_finite_differences(void **state)
{
    (void)state;
    uint32_t seed = 12345u;
    const float h = 1e-3f;
    for (int n = 0; n < 200; ++n) {
        const int leg = n % HYQ_NUM_LEGS;
        float q[3], J[3][3];
        random_q(&seed, leg, 0.0f, q);
        leg_jacobian(leg, q, J);
        for (int c = 0; c < 3; ++c) {
            float qp[3] = { q[0], q[1], q[2] }, qm[3] = { q[0], q[1], q[2] }, pp[3], pm[3];
            qp[c] += h;
            qm[c] -= h;
            leg_fk(leg, qp, pp);
            leg_fk(leg, qm, pm);
            for (int r = 0; r < 3; ++r)
                assert_float_equal(J[r][c], (pp[r] - pm[r]) / (2.0f * h), 2e-4f);
        }
    }
}

static void test_ik_round_trip_inside_limits(void **state)
{
    (void)state;
    uint32_t seed = 777u;
    float worst = 0.0f;
    for (int n = 0; n < 2000; ++n) {
        const int leg = n % HYQ_NUM_LEGS;
        float q[3], p[3], qi[3], pi[3];
        random_q(&seed, leg, 0.0f, q);
        /* The closed-form IK covers feet below the HAA axis in the leg plane (L > 0). */
        if (leg_plane_reach(q) < 0.05f) continue;
        leg_fk(leg, q, p);
        assert_int_equal(leg_ik(leg, p, qi), 0);
        leg_fk(leg, qi, pi);
        for (int k = 0; k < 3; ++k) {
            assert_float_equal(qi[k], q[k], 1e-4f);
            assert_float_equal(pi[k], p[k], 2e-5f);
            const float e = fabsf(qi[k] - q[k]);
            if (e > worst) worst = e;
        }
        /* Knee branch: front q2 < 0, hind q2 > 0. */
        if (leg == HYQ_LF || leg == HYQ_RF) assert_true(qi[2] < 0.0f);
        else assert_true(qi[2] > 0.0f);
    }
    print_message("IK round trip: worst joint error %.3g rad\n", (double)worst);
}

static void test_ik_clamps_out_of_reach(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        float h[3], q[3], p[3];
        leg_hip_offset(leg, h);
        const float far[3] = { h[0], h[1], h[2] - 1.5f };   /* beyond d0 + l1 + l2 = 0.776 */
        assert_int_equal(leg_ik(leg, far, q), 1);
        assert_float_equal(q[2], 0.0f, 1e-3f);              /* knee straight: nearest reach */
        leg_fk(leg, q, p);
        assert_float_equal(p[2], h[2] - (HYQ_D0 + HYQ_L1 + HYQ_L2), 1e-4f);
        const float near[3] = { h[0], h[1], h[2] - HYQ_D0 - 0.001f };  /* closer than |l1 - l2| */
        assert_int_equal(leg_ik(leg, near, q), 1);
    }
}

static void test_velocity_ik_inverts_jacobian(void **state)
{
    (void)state;
    uint32_t seed = 99u;
    for (int n = 0; n < 400; ++n) {
        const int leg = n % HYQ_NUM_LEGS;
        float q[3], qd[3], J[3][3], pd[3], qd2[3];
        random_q(&seed, leg, 0.0f, q);
        for (int k = 0; k < 3; ++k) qd[k] = 4.0f * uniform(&seed) - 2.0f;
        leg_jacobian(leg, q, J);
        for (int r = 0; r < 3; ++r) pd[r] = J[r][0] * qd[0] + J[r][1] * qd[1] + J[r][2] * qd[2];
        /* Skip configurations near L = 0 (foot level with the HAA axis): singular. */
        if (leg_plane_reach(q) < 0.05f) continue;
        assert_int_equal(leg_ik_vel(leg, q, pd, qd2), 0);
        for (int k = 0; k < 3; ++k) assert_float_equal(qd2[k], qd[k], 2e-3f);
    }
}

static void test_velocity_ik_reports_singularity(void **state)
{
    (void)state;
    /* Straight knee (q2 = 0, outside the KFE limits): det J = 0. */
    const float q[3] = { 0.1f, 0.3f, 0.0f };
    const float pd[3] = { 0.1f, 0.0f, 0.1f };
    float qd[3] = { 1.0f, 1.0f, 1.0f };
    assert_int_equal(leg_ik_vel(HYQ_LF, q, pd, qd), 1);
    for (int k = 0; k < 3; ++k) assert_float_equal(qd[k], 0.0f, 0.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_standing_pose_check_values),
        cmocka_unit_test(test_other_check_values),
        cmocka_unit_test(test_sign_conventions),
        cmocka_unit_test(test_jacobian_matches_finite_differences),
        cmocka_unit_test(test_ik_round_trip_inside_limits),
        cmocka_unit_test(test_ik_clamps_out_of_reach),
        cmocka_unit_test(test_velocity_ik_inverts_jacobian),
        cmocka_unit_test(test_velocity_ik_reports_singularity),
    };
    return cmocka_run_group_tests_name("leg_kinematics", tests, NULL, NULL);
}
