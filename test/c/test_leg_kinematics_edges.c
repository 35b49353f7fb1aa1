/*
 * test_leg_kinematics_edges.c - firmware/leg_kinematics.c against a float64
 * FK and Jacobian written here (docs/reference/hyq.md §5), and at the edges
 * of its branches: the IK's round-off tolerance at each joint limit (inside
 * it: accepted and clamped exactly; beyond it: rejected), the HAA law's stops
 * and its leg-too-short and foot-above-axis cases, the velocity IK's
 * singular bound.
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
static const float k_hip[HYQ_NUM_LEGS][3] = HYQ_HIP_OFFSET_INIT;
static const float k_side[HYQ_NUM_LEGS] = HYQ_LEG_SIDE_INIT;

static void ref_fk(int leg, const double q[3], double p[3])
{
    const double l1 = (double)HYQ_L1, l2 = (double)HYQ_L2, d0 = (double)HYQ_D0;
    const double a = l1 * sin(q[1]) + l2 * sin(q[1] + q[2]);
    const double L = d0 + l1 * cos(q[1]) + l2 * cos(q[1] + q[2]);
    p[0] = (double)k_hip[leg][0] - a;
    p[1] = (double)k_hip[leg][1] - (double)k_side[leg] * sin(q[0]) * L;
    p[2] = (double)k_hip[leg][2] - cos(q[0]) * L;
}

static void ref_jacobian(int leg, const double q[3], double J[3][3])
{
    const double l1 = (double)HYQ_L1, l2 = (double)HYQ_L2, d0 = (double)HYQ_D0, s = (double)k_side[leg];
    const double a = l1 * sin(q[1]) + l2 * sin(q[1] + q[2]), a2 = l2 * sin(q[1] + q[2]);
    const double L = d0 + l1 * cos(q[1]) + l2 * cos(q[1] + q[2]);
    const double b = L - d0, b2 = l2 * cos(q[1] + q[2]);
    /* d a / d q1 = b, d a / d q2 = b2, d L / d q1 = -a, d L / d q2 = -a2. */
    J[0][0] = 0.0;                  J[0][1] = -b;                    J[0][2] = -b2;
    J[1][0] = -s * cos(q[0]) * L;   J[1][1] = s * sin(q[0]) * a;     J[1][2] = s * sin(q[0]) * a2;
    J[2][0] = sin(q[0]) * L;        J[2][1] = cos(q[0]) * a;         J[2][2] = cos(q[0]) * a2;
}

static const float k_qs[][3] = {
    { 0.3f, -0.5f, -1.2f }, { -0.9f, 1.0f, -2.0f }, { 0.1f, 0.7f, 0.8f },
    { -0.2f, -1.0f, 2.2f }, { 0.4f, 0.8f, 2.4f }, { -1.1f, 0.2f, -0.5f },
};

static void test_fk_and_jacobian_match_float64(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        float h[3];
        leg_hip_offset(leg, h);
        for (int k = 0; k < 3; ++k) assert_float_equal(h[k], k_hip[leg][k], 0.0f);
        for (size_t n = 0; n < sizeof k_qs / sizeof k_qs[0]; ++n) {
            const double qd[3] = { (double)k_qs[n][0], (double)k_qs[n][1], (double)k_qs[n][2] };
            double pr[3], Jr[3][3];
            float p[3], J[3][3];
            ref_fk(leg, qd, pr);
            ref_jacobian(leg, qd, Jr);
            leg_fk(leg, k_qs[n], p);
            leg_jacobian(leg, k_qs[n], J);
            for (int r = 0; r < 3; ++r) {
                assert_float_equal(p[r], (float)pr[r], 1e-6f);
                for (int c = 0; c < 3; ++c) assert_float_equal(J[r][c], (float)Jr[r][c], 1e-6f);
            }
        }
    }
}

/* A foot placed with one joint 'off' past a limit (FK in float64): within the
 * 1e-4 rad round-off tolerance it is accepted and that joint returned exactly
 * at the limit; at 1e-3 rad it is rejected and the angles are clamped. */
static void ik_at(int leg, const double q[3], float out[3], int *rc)
{
    double p[3];
    ref_fk(leg, q, p);
    const float pf[3] = { (float)p[0], (float)p[1], (float)p[2] };
    *rc = leg_ik(leg, pf, out);
}

static void test_ik_tolerance_at_every_limit(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        float qs[3];
        hyq_standing_leg(leg, qs);
        for (int j = 1; j < 3; ++j) {       /* HFE, KFE (HAA: below) */
            for (int side = 0; side < 2; ++side) {
                const double lim = (double)(side ? k_upper[HYQ_JIDX(leg, j)] : k_lower[HYQ_JIDX(leg, j)]);
                const double dir = side ? 1.0 : -1.0;
                double q[3] = { (double)qs[0], (double)qs[1], (double)qs[2] };
                float out[3];
                int rc;
                /* The other joint kept where the foot stays reachable and in limits. */
                q[j] = lim + dir * 3e-5;
                ik_at(leg, q, out, &rc);
                assert_int_equal(rc, LEG_IK_OK);
                assert_float_equal(out[j], (float)lim, 0.0f);
                q[j] = lim - dir * 0.05;     /* inside: returned as it is */
                ik_at(leg, q, out, &rc);
                assert_int_equal(rc, LEG_IK_OK);
                assert_float_equal(out[j], (float)q[j], 5e-5f);
                q[j] = lim + dir * 1e-3;     /* past the tolerance */
                ik_at(leg, q, out, &rc);
                assert_int_equal(rc, LEG_IK_OUTSIDE_LIMITS);
                for (int k = 0; k < 3; ++k) {
                    assert_true(out[k] >= k_lower[HYQ_JIDX(leg, k)]);
                    assert_true(out[k] <= k_upper[HYQ_JIDX(leg, k)]);
                }
                assert_float_equal(out[j], (float)lim, 0.0f);
            }
        }
        /* HAA at each stop, foot well away from the axis (r ~ 0.6 m). */
        for (int side = 0; side < 2; ++side) {
            const double lim = (double)(side ? k_upper[HYQ_JIDX(leg, 0)] : k_lower[HYQ_JIDX(leg, 0)]);
            const double dir = side ? 1.0 : -1.0;
            double q[3] = { lim + dir * 3e-5, (double)qs[1], (double)qs[2] };
            float out[3];
            int rc;
            ik_at(leg, q, out, &rc);
            assert_int_equal(rc, LEG_IK_OK);
            assert_float_equal(out[0], (float)lim, 0.0f);
            q[0] = lim + dir * 1e-3;
            ik_at(leg, q, out, &rc);
            assert_int_equal(rc, LEG_IK_OUTSIDE_LIMITS);
            assert_float_equal(out[0], (float)lim, 0.0f);
            assert_float_equal(out[1], qs[1], 1e-4f);
            assert_float_equal(out[2], qs[2], 1e-4f);
        }
    }
}

/* Near the HAA axis the HAA angle barely moves the foot: an HAA excess of
 * 1e-3 rad is accepted while it moves the foot by < 1e-6 m (r < 1e-3 m),
 * rejected once it moves it farther. */
static void test_ik_haa_tolerance_near_the_axis(void **state)
{
    (void)state;
    /* Hind leg, HFE 0.8, KFE chosen so that L = d0 + l1 cos q1 + l2 cos(q1 + q2) = r. */
    const int leg = HYQ_LH;
    const double l1 = (double)HYQ_L1, l2 = (double)HYQ_L2, d0 = (double)HYQ_D0, q1 = 0.8;
    const double rs[2] = { 5e-4, 5e-3 };
    for (int n = 0; n < 2; ++n) {
        const double c12 = (rs[n] - d0 - l1 * cos(q1)) / l2;
        const double q[3] = { (double)k_upper[HYQ_JIDX(leg, 0)] + 1e-3, q1, acos(c12) - q1 };
        float out[3];
        int rc;
        assert_true(isfinite(q[2]) && q[2] < (double)k_upper[HYQ_JIDX(leg, 2)]);
        ik_at(leg, q, out, &rc);
        assert_int_equal(rc, n == 0 ? LEG_IK_OK : LEG_IK_OUTSIDE_LIMITS);
        assert_float_equal(out[0], k_upper[HYQ_JIDX(leg, 0)], 0.0f);
    }
}

/* The HAA law against its closed form in float64 (asin and its derivative). */
static void test_haa_law_matches_float64(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        const double s = (double)k_side[leg], l1 = (double)HYQ_L1, l2 = (double)HYQ_L2;
        const float q[3] = { 0.0f, 0.5f, (leg < 2) ? -1.1f : 1.1f };
        const float qd[3] = { 0.0f, 1.3f, -0.7f };
        const double L = (double)HYQ_D0 + l1 * cos((double)q[1]) + l2 * cos((double)(q[1] + q[2]));
        const double Ld = -(l1 * sin((double)q[1]) * (double)qd[1]
                            + l2 * sin((double)(q[1] + q[2])) * (double)(qd[1] + qd[2]));
        const float offs[] = { -0.12f, -0.05f, 0.0f, 0.04f, 0.1f };
        for (size_t n = 0; n < sizeof offs / sizeof offs[0]; ++n) {
            const float y = k_hip[leg][1] + offs[n];
            const double c = s * ((double)k_hip[leg][1] - (double)y);
            const double a = asin(c / L);
            const double rate = -c * Ld / (L * L) / sqrt(1.0 - (c / L) * (c / L));
            float q0, qd0;
            leg_haa_for_lateral(leg, y, q, qd, &q0, &qd0);
            const double lo = (double)k_lower[HYQ_JIDX(leg, 0)], hi = (double)k_upper[HYQ_JIDX(leg, 0)];
            if (a >= lo && a <= hi) {
                assert_float_equal(q0, (float)a, 1e-5f);
                assert_float_equal(qd0, (float)rate, 1e-4f);
                if (offs[n] != 0.0f) assert_true(fabs(rate) > 1e-3);
            } else {
                assert_float_equal(q0, (float)(a < lo ? lo : hi), 0.0f);
                assert_float_equal(qd0, 0.0f, 0.0f);
            }
        }
    }
}

/* HAA stops: a lateral target past either stop holds the stop at rate 0; a
 * target the leg is too short to reach (|c| >= L) and a leg folded above the
 * axis (L <= 0) give the stop on the side of the target. */
static void test_haa_law_stops_and_degenerate_legs(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        const float s = k_side[leg];
        const float lo = k_lower[HYQ_JIDX(leg, 0)], hi = k_upper[HYQ_JIDX(leg, 0)];
        const float q[3] = { 0.0f, 0.5f, (leg < 2) ? -1.1f : 1.1f };
        const float qd[3] = { 0.0f, 1.3f, -0.7f };
        const float L = HYQ_D0 + HYQ_L1 * cosf(q[1]) + HYQ_L2 * cosf(q[1] + q[2]);
        float q0, qd0;
        /* c = s (h_y - y) = L sin(a): just inside each stop, then past it. */
        const float y_hi_in = k_hip[leg][1] - s * L * sinf(hi - 0.01f);
        leg_haa_for_lateral(leg, y_hi_in, q, qd, &q0, &qd0);
        assert_float_equal(q0, hi - 0.01f, 1e-5f);
        assert_true(fabsf(qd0) > 1e-3f);
        const float y_hi_out = k_hip[leg][1] - s * L * sinf(hi + 0.01f);
        leg_haa_for_lateral(leg, y_hi_out, q, qd, &q0, &qd0);
        assert_float_equal(q0, hi, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
        const float y_lo_in = k_hip[leg][1] - s * L * sinf(lo + 0.01f);
        leg_haa_for_lateral(leg, y_lo_in, q, qd, &q0, &qd0);
        assert_float_equal(q0, lo + 0.01f, 1e-5f);
        assert_true(fabsf(qd0) > 1e-3f);
        const float y_lo_out = k_hip[leg][1] - s * L * sinf(lo - 0.01f);
        leg_haa_for_lateral(leg, y_lo_out, q, qd, &q0, &qd0);
        assert_float_equal(q0, lo, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
        /* Too short: |c| > L on either side (1.5 L: sn is not clamped to 2). */
        leg_haa_for_lateral(leg, k_hip[leg][1] - s * 1.5f * L, q, qd, &q0, &qd0);
        assert_float_equal(q0, hi, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
        leg_haa_for_lateral(leg, k_hip[leg][1] + s * 1.5f * L, q, qd, &q0, &qd0);
        assert_float_equal(q0, lo, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
        leg_haa_for_lateral(leg, k_hip[leg][1] - s * 2.0f * L, q, qd, &q0, &qd0);
        assert_float_equal(q0, hi, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
        leg_haa_for_lateral(leg, k_hip[leg][1] + s * 2.0f * L, q, qd, &q0, &qd0);
        assert_float_equal(q0, lo, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
        /* Folded above the axis (L < 0): the sign of c picks the stop; c = 0 picks lo. */
        const float qf[3] = { 0.0f, 2.0f, 1.0f };
        leg_haa_for_lateral(leg, k_hip[leg][1] - s * 0.1f, qf, qd, &q0, &qd0);
        assert_float_equal(q0, hi, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
        leg_haa_for_lateral(leg, k_hip[leg][1] + s * 0.1f, qf, qd, &q0, &qd0);
        assert_float_equal(q0, lo, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
        leg_haa_for_lateral(leg, k_hip[leg][1], qf, qd, &q0, &qd0);
        assert_float_equal(q0, lo, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
        /* Straight below (c = 0, L > 0): HAA 0 at rate 0. */
        leg_haa_for_lateral(leg, k_hip[leg][1], q, qd, &q0, &qd0);
        assert_float_equal(q0, 0.0f, 0.0f);
        assert_float_equal(qd0, 0.0f, 0.0f);
    }
}

/* qd = J^-1 pd in float64 (by Cramer), and the det bound of 1e-6 m^3. */
static void test_velocity_ik_matches_float64(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        for (size_t n = 0; n < sizeof k_qs / sizeof k_qs[0]; ++n) {
            const double q[3] = { (double)k_qs[n][0], (double)k_qs[n][1], (double)k_qs[n][2] };
            double J[3][3];
            ref_jacobian(leg, q, J);
            const double pd[3] = { 0.3, -0.2, 0.5 };
            const double det = J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1])
                             - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0])
                             + J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
            if (fabs(det) < 1e-3) continue;
            double x[3];
            for (int c = 0; c < 3; ++c) {
                double Jc[3][3];
                for (int r = 0; r < 3; ++r)
                    for (int k = 0; k < 3; ++k) Jc[r][k] = (k == c) ? pd[r] : J[r][k];
                x[c] = (Jc[0][0] * (Jc[1][1] * Jc[2][2] - Jc[1][2] * Jc[2][1])
                      - Jc[0][1] * (Jc[1][0] * Jc[2][2] - Jc[1][2] * Jc[2][0])
                      + Jc[0][2] * (Jc[1][0] * Jc[2][1] - Jc[1][1] * Jc[2][0])) / det;
            }
            const float pdf[3] = { 0.3f, -0.2f, 0.5f };
            float qd[3];
            assert_int_equal(leg_ik_vel(leg, k_qs[n], pdf, qd), 0);
            for (int k = 0; k < 3; ++k) assert_float_equal(qd[k], (float)x[k], 1e-3f * (float)(1.0 + fabs(x[k])));
        }
    }
    /* det J = -l1 l2 L sin q2 (up to sign): L ~ 0 makes it singular. */
    const double l1 = (double)HYQ_L1, l2 = (double)HYQ_L2, d0 = (double)HYQ_D0, q1 = 0.8;
    const double q2 = acos((1e-7 - d0 - l1 * cos(q1)) / l2) - q1;
    const float q[3] = { 0.2f, (float)q1, (float)q2 }, pd[3] = { 0.1f, 0.1f, 0.1f };
    assert_true(isfinite(q[2]) && q[2] > k_lower[HYQ_JIDX(HYQ_LH, 2)] && q[2] < k_upper[HYQ_JIDX(HYQ_LH, 2)]);
    float qd[3] = { 1, 1, 1 };
    assert_int_equal(leg_ik_vel(HYQ_LH, q, pd, qd), 1);
    for (int k = 0; k < 3; ++k) assert_float_equal(qd[k], 0.0f, 0.0f);
}

/* Just out of reach on either side (|cos q2| would be 1.3 and 1.00006): the
 * knee at its straight / folded limit, HFE pointing at the target. */
static void test_ik_out_of_reach_knee_edges(void **state)
{
    (void)state;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        const int front = leg == HYQ_LF || leg == HYQ_RF;
        const float kfe_lo = k_lower[HYQ_JIDX(leg, 2)], kfe_hi = k_upper[HYQ_JIDX(leg, 2)];
        float q[3];
        const float far[3] = { k_hip[leg][0], k_hip[leg][1], k_hip[leg][2] - HYQ_D0 - 0.75f };
        assert_int_equal(leg_ik(leg, far, q), LEG_IK_UNREACHABLE);
        assert_float_equal(q[0], 0.0f, 1e-6f);
        assert_float_equal(q[1], 0.0f, 1e-6f);
        assert_float_equal(q[2], front ? kfe_hi : kfe_lo, 0.0f);   /* as straight as it goes */
        const float near[3] = { k_hip[leg][0], k_hip[leg][1], k_hip[leg][2] - HYQ_D0 - 0.001f };
        assert_int_equal(leg_ik(leg, near, q), LEG_IK_UNREACHABLE);
        assert_float_equal(q[0], 0.0f, 1e-6f);
        assert_float_equal(q[1], 0.0f, 1e-4f);
        assert_float_equal(q[2], front ? kfe_lo : kfe_hi, 0.0f);   /* folded */
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fk_and_jacobian_match_float64),
        cmocka_unit_test(test_ik_tolerance_at_every_limit),
        cmocka_unit_test(test_ik_haa_tolerance_near_the_axis),
        cmocka_unit_test(test_haa_law_matches_float64),
        cmocka_unit_test(test_haa_law_stops_and_degenerate_legs),
        cmocka_unit_test(test_velocity_ik_matches_float64),
        cmocka_unit_test(test_ik_out_of_reach_knee_edges),
    };
    return cmocka_run_group_tests_name("leg_kinematics_edges", tests, NULL, NULL);
}
