/* test_elm_fifo.c - the time buffer: newest-first order, wrap-around over
 * many pushes, zero start, contiguous window. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>

#include "tap_buffer.h"

static void test_rejects_bad_sizes(void **state)
{
    (void)state;
    tap_buffer_t b;
    assert_int_equal(tap_buffer_init(&b, 0, 4), -EINVAL);
    assert_int_equal(tap_buffer_init(&b, TAP_BUFFER_MAX_TAPS + 1, 4), -EINVAL);
    assert_int_equal(tap_buffer_init(&b, 3, TAP_BUFFER_MAX_WIDTH + 1), -EINVAL);
    assert_int_equal(tap_buffer_init(&b, TAP_BUFFER_MAX_TAPS, TAP_BUFFER_MAX_WIDTH), 0);
}

static void test_starts_zero_and_orders_newest_first(void **state)
{
    (void)state;
    tap_buffer_t b;
    tap_buffer_init(&b, 3, 2);
    const float *w = tap_buffer_window(&b);
    for (int i = 0; i < 6; i++)
        assert_float_equal(w[i], 0.0f, 0.0f);
    const float x1[2] = {1.0f, 10.0f}, x2[2] = {2.0f, 20.0f};
    tap_buffer_push(&b, x1);
    tap_buffer_push(&b, x2);
    w = tap_buffer_window(&b);
    const float expect[6] = {2.0f, 20.0f, 1.0f, 10.0f, 0.0f, 0.0f};
    for (int i = 0; i < 6; i++)
        assert_float_equal(w[i], expect[i], 0.0f);
}

/* After every push, for many times the buffer length: window tap t holds
 * the vector pushed t pushes ago. */
static void test_wraps_around(void **state)
{
    (void)state;
    for (int taps = 1; taps <= 7; taps++) {
        tap_buffer_t b;
        tap_buffer_init(&b, taps, 4);
        for (int k = 1; k <= 10 * taps + 3; k++) {
            const float x[4] = {(float)k, (float)k + 0.25f, (float)k + 0.5f, (float)k + 0.75f};
            tap_buffer_push(&b, x);
            const float *w = tap_buffer_window(&b);
            for (int t = 0; t < taps; t++) {
                const float want = (k - t >= 1) ? (float)(k - t) : 0.0f;
                assert_float_equal(w[4 * t], want, 0.0f);
                assert_float_equal(w[4 * t + 3], k - t >= 1 ? want + 0.75f : 0.0f, 0.0f);
            }
        }
    }
}

static void test_full_size_buffer(void **state)
{
    (void)state;
    tap_buffer_t b;
    tap_buffer_init(&b, TAP_BUFFER_MAX_TAPS, 4);
    for (int k = 0; k < 3 * TAP_BUFFER_MAX_TAPS + 5; k++) {
        const float x[4] = {(float)k, 0.0f, 0.0f, -(float)k};
        tap_buffer_push(&b, x);
    }
    const float *w = tap_buffer_window(&b);
    const int last = 3 * TAP_BUFFER_MAX_TAPS + 4;
    for (int t = 0; t < TAP_BUFFER_MAX_TAPS; t++) {
        assert_float_equal(w[4 * t], (float)(last - t), 0.0f);
        assert_float_equal(w[4 * t + 3], -(float)(last - t), 0.0f);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_rejects_bad_sizes),
        cmocka_unit_test(test_starts_zero_and_orders_newest_first),
        cmocka_unit_test(test_wraps_around),
        cmocka_unit_test(test_full_size_buffer),
    };
    return cmocka_run_group_tests_name("elm_fifo", tests, NULL, NULL);
}
