/* test_fast_tanh.c - the hidden layer's tanh (firmware/fast_tanh.h):
 * its max abs error over the whole real line against double tanh, its
 * symmetry, range, special values and monotonicity. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "fast_tanh.h"

static float from_bits(uint32_t b)
{
    float f;
    memcpy(&f, &b, sizeof(f));
    return f;
}

static double abs_err(float x)
{
    return fabs((double)hyq_fast_tanhf(x) - tanh((double)x));
}

/* Every 61st positive finite float (all binades, 35 M points), both signs. */
static void test_error_bound_over_all_binades(void **state)
{
    (void)state;
    double worst = 0.0, worst_libm = 0.0;
    float at = 0.0f;
    for (uint32_t b = 0; b < 0x7f800000u; b += 61u) {
        const float x = from_bits(b);
        const double e = fmax(abs_err(x), abs_err(-x));
        if (e > worst) {
            worst = e;
            at = x;
        }
        worst_libm = fmax(worst_libm, fabs((double)tanhf(x) - tanh((double)x)));
    }
    printf("fast tanh: max abs error %.3g at x = %.9g (libm tanhf: %.3g)\n", worst, (double)at, worst_libm);
    assert_true(worst <= (double)HYQ_FAST_TANH_MAX_ABS_ERR);
}

/* Dense where the hidden units live: [-12, 12] in steps of 2^-16. */
static void test_error_bound_dense_core(void **state)
{
    (void)state;
    double worst = 0.0;
    for (int32_t i = -12 * 65536; i <= 12 * 65536; i++)
        worst = fmax(worst, abs_err((float)i / 65536.0f));
    assert_true(worst <= (double)HYQ_FAST_TANH_MAX_ABS_ERR);
}

static void test_odd_bounded_and_monotone(void **state)
{
    (void)state;
    float prev = -1.0f;
    for (int32_t i = -12 * 8192; i <= 12 * 8192; i++) {
        const float x = (float)i / 8192.0f;
        const float y = hyq_fast_tanhf(x);
        assert_true(y == -hyq_fast_tanhf(-x));
        assert_true(y >= -1.0f && y <= 1.0f);
        assert_true(y >= prev);
        prev = y;
    }
}

static void test_special_values(void **state)
{
    (void)state;
    assert_true(hyq_fast_tanhf(INFINITY) == 1.0f);
    assert_true(hyq_fast_tanhf(-INFINITY) == -1.0f);
    assert_true(hyq_fast_tanhf(1e30f) == 1.0f);
    assert_true(hyq_fast_tanhf(-3.4e38f) == -1.0f);
    assert_true(isnan(hyq_fast_tanhf(NAN)));
    assert_true(fabsf(hyq_fast_tanhf(0.0f)) <= HYQ_FAST_TANH_MAX_ABS_ERR);
    assert_true(fabsf(hyq_fast_tanhf(1e-40f)) <= HYQ_FAST_TANH_MAX_ABS_ERR);   /* subnormal */
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_error_bound_over_all_binades),
        cmocka_unit_test(test_error_bound_dense_core),
        cmocka_unit_test(test_odd_bounded_and_monotone),
        cmocka_unit_test(test_special_values),
    };
    return cmocka_run_group_tests_name("fast_tanh", tests, NULL, NULL);
}
