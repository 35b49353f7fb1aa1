/* test_rls.c - FORCE / RLS (U-D form) on problems with known solutions:
 * after K updates from W0 = 0, P0 = I / alpha, RLS equals ridge regression
 * W = (alpha I + H^T H)^-1 H^T Y and P = (alpha I + H^T H)^-1 exactly. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#include "rls.h"

#define NN 6
#define NO 3
#define K  200

static uint32_t rs = 12345u;
static double rnd(void)        /* xorshift32 -> [-1, 1) */
{
    rs ^= rs << 13; rs ^= rs >> 17; rs ^= rs << 5;
    return (double)(rs >> 8) / 8388608.0 - 1.0;
}

/* Solve A X = B in place (A n x n, B n x m), Gauss-Jordan with partial pivoting. */
static void solve(double *a, double *b, int n, int m)
{
    for (int c = 0; c < n; c++) {
        int p = c;
        for (int r = c + 1; r < n; r++)
            if (fabs(a[r * n + c]) > fabs(a[p * n + c])) p = r;
        for (int j = 0; j < n; j++) { double t = a[c * n + j]; a[c * n + j] = a[p * n + j]; a[p * n + j] = t; }
        for (int j = 0; j < m; j++) { double t = b[c * m + j]; b[c * m + j] = b[p * m + j]; b[p * m + j] = t; }
        for (int r = 0; r < n; r++) {
            if (r == c) continue;
            double f = a[r * n + c] / a[c * n + c];
            for (int j = 0; j < n; j++) a[r * n + j] -= f * a[c * n + j];
            for (int j = 0; j < m; j++) b[r * m + j] -= f * b[c * m + j];
        }
    }
    for (int r = 0; r < n; r++)
        for (int j = 0; j < m; j++) b[r * m + j] /= a[r * n + r];
}

static void test_rejects_bad_config(void **state)
{
    (void)state;
    static rls_t r;
    assert_int_equal(rls_init(&r, 0, 16, 1.0f), -EINVAL);
    assert_int_equal(rls_init(&r, RLS_MAX_N + 1, 16, 1.0f), -EINVAL);
    assert_int_equal(rls_init(&r, 8, RLS_MAX_OUT + 1, 1.0f), -EINVAL);
    assert_int_equal(rls_init(&r, 8, 16, 0.0f), -EINVAL);
    assert_int_equal(rls_init(&r, 8, 16, NAN), -EINVAL);
    assert_int_equal(rls_init(&r, 8, 16, 1e-4f), 0);
}

static void run_ridge_case(float alpha, double noise)
{
    static rls_t r;
    assert_int_equal(rls_init(&r, NN, NO, alpha), 0);
    double wtrue[NN * NO], H[K * NN], Y[K * NO];
    for (int i = 0; i < NN * NO; i++) wtrue[i] = rnd();
    for (int k = 0; k < K; k++) {
        float h[NN], y[NO];
        for (int i = 0; i < NN; i++) { H[k * NN + i] = rnd(); h[i] = (float)H[k * NN + i]; }
        for (int o = 0; o < NO; o++) {
            double s = noise * rnd();
            for (int i = 0; i < NN; i++) s += wtrue[i * NO + o] * H[k * NN + i];
            y[o] = (float)s;
            Y[k * NO + o] = (double)y[o];
        }
        float p_h = 0.0f;        /* 1 + h^T P h from the state before the update */
        {
            float P[NN * NN];
            rls_get_p(&r, P);
            for (int i = 0; i < NN; i++)
                for (int j = 0; j < NN; j++) p_h += h[i] * P[i * NN + j] * h[j];
        }
        const float a = rls_update(&r, h, y);
        assert_float_equal(a, 1.0f + p_h, 1e-4f * (1.0f + p_h));
    }
    /* Ridge solution and inverse. */
    double A[NN * NN], B[NN * NO], Ainv[NN * NN], I[NN * NN];
    for (int i = 0; i < NN; i++)
        for (int j = 0; j < NN; j++) {
            double s = (i == j) ? (double)alpha : 0.0;
            for (int k = 0; k < K; k++) s += H[k * NN + i] * H[k * NN + j];
            A[i * NN + j] = s;
            I[i * NN + j] = (i == j);
        }
    for (int i = 0; i < NN; i++)
        for (int o = 0; o < NO; o++) {
            double s = 0.0;
            for (int k = 0; k < K; k++) s += H[k * NN + i] * Y[k * NO + o];
            B[i * NO + o] = s;
        }
    memcpy(Ainv, A, sizeof A);
    solve(Ainv, I, NN, NN);                   /* I <- A^-1 */
    solve(A, B, NN, NO);                      /* B <- A^-1 H^T Y */
    for (int i = 0; i < NN; i++)
        for (int o = 0; o < NO; o++)
            assert_float_equal(r.w[i * RLS_MAX_OUT + o], B[i * NO + o], 2e-4);
    float P[NN * NN];
    rls_get_p(&r, P);
    for (int i = 0; i < NN * NN; i++)
        assert_float_equal(P[i], I[i], 1e-5 + 1e-3 * fabs(I[i]));
    if (noise == 0.0 && alpha < 1e-3f)
        for (int i = 0; i < NN * NO; i++)
            assert_float_equal(r.w[(i / NO) * RLS_MAX_OUT + i % NO], wtrue[i], 1e-3);
}

static void test_equals_ridge_regression(void **state)
{
    (void)state;
    run_ridge_case(1.0f, 0.1);
    run_ridge_case(10.0f, 0.3);
}

static void test_recovers_exact_linear_map(void **state)
{
    (void)state;
    run_ridge_case(1e-4f, 0.0);
}

static void test_a_posteriori_error_shrinks(void **state)
{
    (void)state;
    static rls_t r;
    rls_init(&r, NN, 1, 1e-2f);
    const float h[NN] = {1.0f, 0.5f, -0.5f, 0.25f, 0.0f, 2.0f}, y[1] = {3.0f};
    float before, after;
    rls_predict(&r, h, &before);
    float a = rls_update(&r, h, y);
    rls_predict(&r, h, &after);
    /* RLS: posterior error = prior error / (1 + h^T P h). */
    assert_float_equal(after - y[0], (before - y[0]) / a, 1e-5f);
    assert_float_equal(r.err[0], before - y[0], 1e-6f);
}

static void test_non_finite_input_leaves_state(void **state)
{
    (void)state;
    static rls_t r, copy;
    rls_init(&r, NN, NO, 1.0f);
    const float h[NN] = {1, 2, 3, 4, 5, 6}, y[NO] = {1, 2, 3};
    rls_update(&r, h, y);
    copy = r;
    float hb[NN] = {1, 2, NAN, 4, 5, 6}, yb[NO] = {1, INFINITY, 3};
    assert_float_equal(rls_update(&r, hb, y), -1.0f, 0.0f);
    assert_float_equal(rls_update(&r, h, yb), -1.0f, 0.0f);
    assert_memory_equal(&r, &copy, sizeof r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rejects_bad_config),
        cmocka_unit_test(test_equals_ridge_regression),
        cmocka_unit_test(test_recovers_exact_linear_map),
        cmocka_unit_test(test_a_posteriori_error_shrinks),
        cmocka_unit_test(test_non_finite_input_leaves_state),
    };
    return cmocka_run_group_tests_name("rls", tests, NULL, NULL);
}
