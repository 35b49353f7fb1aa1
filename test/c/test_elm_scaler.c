/* test_elm_scaler.c - the online MinMax scaler: fitting, mapping onto
 * [lo, hi], the out-of-range policy (clamp, NaN -> mid-point), inverse. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>

#include "minmax_scaler.h"

static void test_rejects_bad_config(void **state)
{
    (void)state;
    minmax_scaler_t s;
    assert_int_equal(minmax_init(&s, 0, -1.5f, 1.5f), -EINVAL);
    assert_int_equal(minmax_init(&s, MINMAX_MAX_CHANNELS + 1, -1.5f, 1.5f), -EINVAL);
    assert_int_equal(minmax_init(&s, 4, 1.5f, 1.5f), -EINVAL);
    assert_int_equal(minmax_init(&s, 4, -1.5f, 1.5f), 0);
}

static void test_maps_fitted_range_onto_interval(void **state)
{
    (void)state;
    minmax_scaler_t s;
    minmax_init(&s, 2, -1.5f, 1.5f);
    const float a[2] = {0.0f, -100.0f}, b[2] = {400.0f, 100.0f}, c[2] = {100.0f, 0.0f};
    minmax_fit(&s, a);
    minmax_fit(&s, b);
    minmax_fit(&s, c);                       /* inside: does not widen */
    assert_float_equal(s.min[0], 0.0f, 0.0f);
    assert_float_equal(s.max[0], 400.0f, 0.0f);
    float out[2];
    minmax_transform(&s, a, out);
    assert_float_equal(out[0], -1.5f, 1e-6f);
    assert_float_equal(out[1], -1.5f, 1e-6f);
    minmax_transform(&s, b, out);
    assert_float_equal(out[0], 1.5f, 1e-6f);
    assert_float_equal(out[1], 1.5f, 1e-6f);
    minmax_transform(&s, c, out);
    assert_float_equal(out[0], -0.75f, 1e-6f);  /* 100 N of 0..400 N -> a quarter up */
    assert_float_equal(out[1], 0.0f, 1e-6f);
}

static void test_out_of_range_is_clamped_and_nan_is_mid(void **state)
{
    (void)state;
    minmax_scaler_t s;
    minmax_init(&s, 3, -1.5f, 1.5f);
    const float a[3] = {0.0f, 0.0f, 0.0f}, b[3] = {400.0f, 400.0f, 400.0f};
    minmax_fit(&s, a);
    minmax_fit(&s, b);
    const float x[3] = {900.0f, -50.0f, NAN};
    float out[3];
    minmax_transform(&s, x, out);
    assert_float_equal(out[0], 1.5f, 0.0f);
    assert_float_equal(out[1], -1.5f, 0.0f);
    assert_float_equal(out[2], 0.0f, 0.0f);
    /* A non-finite sample never widens the range. */
    const float bad[3] = {INFINITY, -INFINITY, NAN};
    minmax_fit(&s, bad);
    assert_float_equal(s.max[0], 400.0f, 0.0f);
    assert_float_equal(s.min[1], 0.0f, 0.0f);
}

static void test_empty_or_constant_channel_maps_to_mid(void **state)
{
    (void)state;
    minmax_scaler_t s;
    minmax_init(&s, 2, -1.0f, 3.0f);          /* mid-point 1 */
    const float x[2] = {5.0f, 7.0f};
    float out[2], back[2];
    minmax_transform(&s, x, out);             /* nothing fitted yet */
    assert_float_equal(out[0], 1.0f, 0.0f);
    minmax_fit(&s, x);                        /* one sample: zero range */
    minmax_transform(&s, x, out);
    assert_float_equal(out[1], 1.0f, 0.0f);
    minmax_inverse(&s, out, back);            /* degenerate: the only value seen */
    assert_float_equal(back[0], 5.0f, 0.0f);
    assert_float_equal(back[1], 7.0f, 0.0f);
}

static void test_inverse_round_trips_and_extrapolates(void **state)
{
    (void)state;
    minmax_scaler_t s;
    minmax_init(&s, 1, -1.0f, 1.0f);
    const float lo[1] = {-2.0f}, hi[1] = {0.5f};
    minmax_fit(&s, lo);
    minmax_fit(&s, hi);
    for (float v = -2.0f; v <= 0.5f; v += 0.125f) {
        float xs, back;
        minmax_transform(&s, &v, &xs);
        minmax_inverse(&s, &xs, &back);
        assert_float_equal(back, v, 1e-6f);
    }
    const float beyond = 1.2f;               /* readout overshoot is not clamped */
    float back;
    minmax_inverse(&s, &beyond, &back);
    assert_float_equal(back, -2.0f + 2.2f * 1.25f, 1e-6f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rejects_bad_config),
        cmocka_unit_test(test_maps_fitted_range_onto_interval),
        cmocka_unit_test(test_out_of_range_is_clamped_and_nan_is_mid),
        cmocka_unit_test(test_empty_or_constant_channel_maps_to_mid),
        cmocka_unit_test(test_inverse_round_trips_and_extrapolates),
    };
    return cmocka_run_group_tests_name("elm_scaler", tests, NULL, NULL);
}
