/*
 * test_linalg_exact.c - firmware/linalg_small.c on hand-worked cases whose
 * answers are exact in float32 (small integers), against a float64
 * reference written here, and at each boundary of its two rejections
 * (a non-positive Cholesky pivot, |det| against det_min).
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <cmocka.h>

#include "linalg_small.h"

/* M = L L^T for an integer lower-triangular L with a distinct entry in
 * every place (and pivots 1, 2), so that every product of the factorisation
 * and both substitutions shows in x.  The upper triangle holds NaN: it must
 * never be read. */
static const float k_L[6][6] = {
    { 1, 0, 0, 0, 0, 0 },
    { 2, 1, 0, 0, 0, 0 },
    { -1, 3, 2, 0, 0, 0 },
    { 1, -2, 1, 1, 0, 0 },
    { 3, 1, -1, 2, 2, 0 },
    { -2, 1, 3, -1, 1, 1 },
};

static void lower_spd(float M[6][6])
{
    for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
            float s = 0.0f;
            for (int k = 0; k < 6; ++k) s += k_L[i][k] * k_L[j][k];
            M[i][j] = (j <= i) ? s : NAN;
        }
    }
}

static void test_spd_solve6_exact_integer_system(void **state)
{
    (void)state;
    float M[6][6];
    lower_spd(M);
    /* b = M x for x = (1, -2, 3, -1, 2, 1), with M's full (symmetric) product. */
    const float x_true[6] = { 1, -2, 3, -1, 2, 1 };
    float b[6];
    for (int i = 0; i < 6; ++i) {
        float s = 0.0f;
        for (int j = 0; j < 6; ++j) s += ((j <= i) ? M[i][j] : M[j][i]) * x_true[j];
        b[i] = s;
    }
    float x[6] = { 9, 9, 9, 9, 9, 9 };
    assert_int_equal(spd_solve6((const float (*)[6])M, b, x), 0);
    for (int i = 0; i < 6; ++i) assert_float_equal(x[i], x_true[i], 1e-4f);
}

/* A plain float64 Cholesky solve to hold a general SPD case against. */
static void ref_spd_solve(const double M[6][6], const double b[6], double x[6])
{
    double L[6][6] = { { 0 } }, y[6];
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j <= i; ++j) {
            double s = M[i][j];
            for (int k = 0; k < j; ++k) s -= L[i][k] * L[j][k];
            L[i][j] = (i == j) ? sqrt(s) : s / L[j][j];
        }
    for (int i = 0; i < 6; ++i) {
        double s = b[i];
        for (int k = 0; k < i; ++k) s -= L[i][k] * y[k];
        y[i] = s / L[i][i];
    }
    for (int i = 5; i >= 0; --i) {
        double s = y[i];
        for (int k = i + 1; k < 6; ++k) s -= L[k][i] * x[k];
        x[i] = s / L[i][i];
    }
}

static void test_spd_solve6_matches_float64_reference(void **state)
{
    (void)state;
    /* A diagonally dominant symmetric M with non-integer entries. */
    float M[6][6];
    double Md[6][6];
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) {
            const float v = (i == j) ? (3.0f + 0.5f * (float)i) : 0.3f / (float)(1 + i + j) * ((i + j) % 2 ? -1.0f : 1.0f);
            M[i][j] = v;
            Md[i][j] = (double)v;
        }
    const float b[6] = { 0.7f, -1.3f, 2.1f, 0.4f, -0.9f, 1.6f };
    double bd[6], xd[6];
    for (int i = 0; i < 6; ++i) bd[i] = (double)b[i];
    ref_spd_solve((const double (*)[6])Md, bd, xd);
    float x[6];
    assert_int_equal(spd_solve6((const float (*)[6])M, b, x), 0);
    for (int i = 0; i < 6; ++i) assert_float_equal(x[i], (float)xd[i], 1e-6f);
}

/* Each pivot: exactly 0 is rejected (sum > 0 is the test), a tiny positive
 * one accepted; NaN rejected; x is zeroed on every rejection. */
static void test_spd_solve6_rejects_non_positive_pivots(void **state)
{
    (void)state;
    const float b[6] = { 1, 2, 3, 4, 5, 6 };
    for (int p = 0; p < 6; ++p) {
        float M[6][6];
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j) M[i][j] = (i == j) ? 4.0f : 0.0f;
        float x[6] = { 7, 7, 7, 7, 7, 7 };
        M[p][p] = 0.0f;
        assert_int_equal(spd_solve6((const float (*)[6])M, b, x), -1);
        for (int i = 0; i < 6; ++i) assert_float_equal(x[i], 0.0f, 0.0f);
        M[p][p] = -1.0f;
        for (int i = 0; i < 6; ++i) x[i] = 7.0f;
        assert_int_equal(spd_solve6((const float (*)[6])M, b, x), -1);
        for (int i = 0; i < 6; ++i) assert_float_equal(x[i], 0.0f, 0.0f);
        M[p][p] = NAN;
        for (int i = 0; i < 6; ++i) x[i] = 7.0f;
        assert_int_equal(spd_solve6((const float (*)[6])M, b, x), -1);
        for (int i = 0; i < 6; ++i) assert_float_equal(x[i], 0.0f, 0.0f);
        M[p][p] = 0x1p-20f;                    /* positive: accepted, x = b / diag */
        assert_int_equal(spd_solve6((const float (*)[6])M, b, x), 0);
        for (int i = 0; i < 6; ++i)
            assert_float_equal(x[i], b[i] / ((i == p) ? 0x1p-20f : 4.0f), 0.0f);
    }
    /* A pivot that reaches 0 only after the elimination: [[1, 1], [1, 1]]. */
    float M[6][6];
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) M[i][j] = (i == j) ? 1.0f : 0.0f;
    M[4][3] = 1.0f;
    float x[6] = { 7, 7, 7, 7, 7, 7 };
    assert_int_equal(spd_solve6((const float (*)[6])M, b, x), -1);
    for (int i = 0; i < 6; ++i) assert_float_equal(x[i], 0.0f, 0.0f);
}

static void ref_rot(double r, double p, double y, double R[3][3])
{
    const double Rx[3][3] = { { 1, 0, 0 }, { 0, cos(r), -sin(r) }, { 0, sin(r), cos(r) } };
    const double Ry[3][3] = { { cos(p), 0, sin(p) }, { 0, 1, 0 }, { -sin(p), 0, cos(p) } };
    const double Rz[3][3] = { { cos(y), -sin(y), 0 }, { sin(y), cos(y), 0 }, { 0, 0, 1 } };
    double T[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            T[i][j] = 0.0;
            for (int k = 0; k < 3; ++k) T[i][j] += Ry[i][k] * Rx[k][j];
        }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            R[i][j] = 0.0;
            for (int k = 0; k < 3; ++k) R[i][j] += Rz[i][k] * T[k][j];
        }
}

static void test_rot_from_rpy_is_rz_ry_rx(void **state)
{
    (void)state;
    const float angles[][3] = { { 0.3f, -0.7f, 1.1f }, { -1.2f, 0.4f, -2.5f }, { 2.0f, 1.3f, 0.2f } };
    for (size_t n = 0; n < sizeof angles / sizeof angles[0]; ++n) {
        float R[3][3];
        double Rd[3][3];
        rot_from_rpy(angles[n][0], angles[n][1], angles[n][2], R);
        ref_rot((double)angles[n][0], (double)angles[n][1], (double)angles[n][2], Rd);
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j) assert_float_equal(R[i][j], (float)Rd[i][j], 1e-6f);
    }
}

static const float k_A[3][3] = { { 2, -1, 3 }, { 5, 4, -2 }, { -3, 7, 6 } };

static void test_mat3_products_are_exact(void **state)
{
    (void)state;
    const float x[3] = { 1, -2, 3 };
    float y[3];
    mat3_mul_vec(k_A, x, y);
    assert_float_equal(y[0], 2 + 2 + 9, 0.0f);
    assert_float_equal(y[1], 5 - 8 - 6, 0.0f);
    assert_float_equal(y[2], -3 - 14 + 18, 0.0f);
    mat3_tmul_vec(k_A, x, y);
    assert_float_equal(y[0], 2 - 10 - 9, 0.0f);
    assert_float_equal(y[1], -1 - 8 + 21, 0.0f);
    assert_float_equal(y[2], 3 + 4 + 18, 0.0f);
}

/* det k_A = 2 (24 + 14) + 1 (30 - 6) + 3 (35 + 12) = 76 + 24 + 141 = 241. */
static void test_mat3_solve_exact_and_its_det_bound(void **state)
{
    (void)state;
    const float x_true[3] = { 3, -1, 2 };
    float b[3], x[3];
    mat3_mul_vec(k_A, x_true, b);
    assert_int_equal(mat3_solve(k_A, b, 1.0f, x), 0);
    for (int i = 0; i < 3; ++i) assert_float_equal(x[i], x_true[i], 1e-6f);
    /* Each unit right-hand side: the columns of A^-1 = adj(A) / 241. */
    const float adj[3][3] = { { 38, 27, -10 }, { -24, 21, 19 }, { 47, -11, 13 } };
    for (int c = 0; c < 3; ++c) {
        const float e[3] = { c == 0 ? 1.0f : 0.0f, c == 1 ? 1.0f : 0.0f, c == 2 ? 1.0f : 0.0f };
        assert_int_equal(mat3_solve(k_A, e, 1.0f, x), 0);
        for (int r = 0; r < 3; ++r) assert_float_equal(x[r], adj[r][c] / 241.0f, 1e-7f);
    }
    /* |det| = det_min is accepted, just above it rejected with x = 0. */
    assert_int_equal(mat3_solve(k_A, b, 241.0f, x), 0);
    for (int i = 0; i < 3; ++i) assert_float_equal(x[i], x_true[i], 1e-6f);
    assert_int_equal(mat3_solve(k_A, b, nextafterf(241.0f, 1e9f), x), -1);
    for (int i = 0; i < 3; ++i) assert_float_equal(x[i], 0.0f, 0.0f);
    /* A negative det (two rows swapped): |det| counts. */
    const float B[3][3] = { { 5, 4, -2 }, { 2, -1, 3 }, { -3, 7, 6 } };
    float bb[3];
    mat3_mul_vec(B, x_true, bb);
    assert_int_equal(mat3_solve(B, bb, 241.0f, x), 0);
    for (int i = 0; i < 3; ++i) assert_float_equal(x[i], x_true[i], 1e-6f);
    assert_int_equal(mat3_solve(B, bb, nextafterf(241.0f, 1e9f), x), -1);
    /* A NaN det is rejected. */
    const float N[3][3] = { { NAN, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    x[0] = x[1] = x[2] = 5.0f;
    assert_int_equal(mat3_solve(N, bb, 0.0f, x), -1);
    for (int i = 0; i < 3; ++i) assert_float_equal(x[i], 0.0f, 0.0f);
}

static void test_vec_all_finite(void **state)
{
    (void)state;
    float v[4] = { 1.0f, -3.0e38f, 0x1p-149f, 0.0f };
    assert_int_equal(vec_all_finite(v, 4), 1);
    v[3] = INFINITY;
    assert_int_equal(vec_all_finite(v, 4), 0);
    assert_int_equal(vec_all_finite(v, 3), 1);
    v[0] = NAN;
    assert_int_equal(vec_all_finite(v, 1), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_spd_solve6_exact_integer_system),
        cmocka_unit_test(test_spd_solve6_matches_float64_reference),
        cmocka_unit_test(test_spd_solve6_rejects_non_positive_pivots),
        cmocka_unit_test(test_rot_from_rpy_is_rz_ry_rx),
        cmocka_unit_test(test_mat3_products_are_exact),
        cmocka_unit_test(test_mat3_solve_exact_and_its_det_bound),
        cmocka_unit_test(test_vec_all_finite),
    };
    return cmocka_run_group_tests_name("linalg_exact", tests, NULL, NULL);
}
