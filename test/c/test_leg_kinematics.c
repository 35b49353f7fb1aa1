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
        /* Near the axis (L ~ 0) HAA is ill-defined: the grid test below covers it. */
        if (fabsf(leg_plane_reach(q)) < 0.05f) continue;
        leg_fk(leg, q, p);
        assert_int_equal(leg_ik(leg, p, qi), LEG_IK_OK);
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

static int in_limits(int leg, const float q[3])
{
    for (int j = 0; j < 3; ++j)
        if (q[j] < k_lower[HYQ_JIDX(leg, j)] || q[j] > k_upper[HYQ_JIDX(leg, j)]) return 0;
    return 1;
}

/* Issue 11, item 7: over the whole joint range (a grid including the limits),
 * leg_fk(leg_ik(p)) == p and the returned angles are inside the limits.  The
 * feet above the HAA axis (L < 0) are part of the grid: there the old IK
 * returned HAA off by pi with success. */
static void test_ik_inverts_fk_over_the_whole_joint_range(void **state)
{
    (void)state;
    enum { N = 24 };
    int above = 0, total = 0;
    float worst = 0.0f;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg)
        for (int a = 0; a <= N; ++a)
            for (int b = 0; b <= N; ++b)
                for (int c = 0; c <= N; ++c) {
                    const int idx[3] = { a, b, c };
                    float q[3], p[3], qi[3], pi[3];
                    for (int j = 0; j < 3; ++j) {
                        const float lo = k_lower[HYQ_JIDX(leg, j)], hi = k_upper[HYQ_JIDX(leg, j)];
                        q[j] = lo + (hi - lo) * (float)idx[j] / (float)N;
                    }
                    leg_fk(leg, q, p);
                    above += leg_plane_reach(q) < 0.0f;
                    ++total;
                    assert_int_equal(leg_ik(leg, p, qi), LEG_IK_OK);
                    assert_true(in_limits(leg, qi));
                    leg_fk(leg, qi, pi);
                    for (int k = 0; k < 3; ++k) {
                        const float e = fabsf(pi[k] - p[k]);
                        if (e > worst) worst = e;
                        assert_true(e < 2e-5f);
                    }
                }
    assert_true(above > 0);   /* the grid does reach the above-axis branch */
    print_message("IK over the joint range: %d configurations, %.2f %% with the foot above the HAA axis, "
                  "worst |fk(ik(p)) - p| %.3g m\n", total, 100.0 * above / total, (double)worst);
}

static void test_ik_reports_targets_outside_the_limits(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        float h[3], q[3];
        leg_hip_offset(leg, h);
        /* Reachable, but the foot far outward needs HAA ~ -1.4 rad (limit -1.22). */
        const float s = (leg == HYQ_LF || leg == HYQ_LH) ? 1.0f : -1.0f;
        const float wide[3] = { h[0], h[1] + s * 0.58f, h[2] - 0.1f };
        assert_int_equal(leg_ik(leg, wide, q), LEG_IK_OUTSIDE_LIMITS);
        assert_true(in_limits(leg, q));
    }
}

static void test_ik_clamps_out_of_reach(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        float h[3], q[3], p[3];
        leg_hip_offset(leg, h);
        const float far[3] = { h[0], h[1], h[2] - 1.5f };   /* beyond d0 + l1 + l2 = 0.776 */
        assert_int_equal(leg_ik(leg, far, q), LEG_IK_UNREACHABLE);
        assert_true(in_limits(leg, q));                     /* the knee as straight as it goes */
        const float kfe_stop = (leg == HYQ_LF || leg == HYQ_RF) ? k_upper[HYQ_JIDX(leg, 2)] : k_lower[HYQ_JIDX(leg, 2)];
        assert_float_equal(q[2], kfe_stop, 1e-6f);
        leg_fk(leg, q, p);
        assert_true(p[2] < h[2] - 0.7f);                    /* pointing at the target */
        const float near[3] = { h[0], h[1], h[2] - HYQ_D0 - 0.001f };  /* closer than |l1 - l2| */
        assert_int_equal(leg_ik(leg, near, q), LEG_IK_UNREACHABLE);
        assert_true(in_limits(leg, q));
    }
}

/* The clock-free HAA law gives the HAA of the IK for a foot at the nominal
 * lateral position, whatever its height and fore-aft position, and its rate
 * is the derivative of its angle. */
static void test_haa_law_matches_ik_and_its_rate(void **state)
{
    (void)state;
    uint32_t seed = 4242u;
    for (int n = 0; n < 400; ++n) {
        const int leg = n % HYQ_NUM_LEGS;
        float q[3], p[3], qi[3];
        hyq_standing_leg(leg, q);
        leg_fk(leg, q, p);
        const float y = p[1];
        p[0] += 0.2f * uniform(&seed) - 0.1f;     /* anywhere in a 20 x 15 cm window */
        p[2] += 0.15f * uniform(&seed);
        assert_int_equal(leg_ik(leg, p, qi), LEG_IK_OK);
        const float qd[3] = { 0.0f, 4.0f * uniform(&seed) - 2.0f, 4.0f * uniform(&seed) - 2.0f };
        float q0, qd0;
        leg_haa_for_lateral(leg, y, qi, qd, &q0, &qd0);
        assert_float_equal(q0, qi[0], 1e-5f);
        const float h = 1e-3f;
        float q2[3] = { qi[0], qi[1] + h * qd[1], qi[2] + h * qd[2] }, q1[3] = { qi[0], qi[1] - h * qd[1], qi[2] - h * qd[2] };
        float a2, a1, unused;
        leg_haa_for_lateral(leg, y, q2, qd, &a2, &unused);
        leg_haa_for_lateral(leg, y, q1, qd, &a1, &unused);
        assert_float_equal(qd0, (a2 - a1) / (2.0f * h), 2e-3f);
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
        cmocka_unit_test(test_ik_inverts_fk_over_the_whole_joint_range),
        cmocka_unit_test(test_ik_reports_targets_outside_the_limits),
        cmocka_unit_test(test_ik_clamps_out_of_reach),
        cmocka_unit_test(test_haa_law_matches_ik_and_its_rate),
        cmocka_unit_test(test_velocity_ik_inverts_jacobian),
        cmocka_unit_test(test_velocity_ik_reports_singularity),
    };
    return cmocka_run_group_tests_name("leg_kinematics", tests, NULL, NULL);
}
