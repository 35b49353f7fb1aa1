/* The delay disturbance line. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "delay_line.h"

static void push(delay_line_t *d, float v, uint32_t delay, float out[DELAY_WIDTH])
{
    float x[DELAY_WIDTH];
    for (int i = 0; i < DELAY_WIDTH; i++)
        x[i] = v + (float)i * 1000.0f;
    delay_line_step(d, x, delay, out);
}

static void test_zero_delay_passes_through(void **state)
{
    (void)state;
    delay_line_t d;
    delay_line_init(&d);
    float out[DELAY_WIDTH];
    for (int k = 0; k < 200; k++) {
        push(&d, (float)k, 0, out);
        assert_float_equal(out[0], (float)k, 0.0f);
        assert_float_equal(out[15], (float)k + 15000.0f, 0.0f);
    }
}

static void test_delay_returns_the_value_of_k_ticks_ago(void **state)
{
    (void)state;
    delay_line_t d;
    delay_line_init(&d);
    float out[DELAY_WIDTH];
    for (int k = 0; k < 3 * DELAY_MAX_TICKS; k++) /* wraps around several times */
        push(&d, (float)k, 7, out), assert_float_equal(out[0], (float)(k >= 7 ? k - 7 : 0), 0.0f);
    /* switching on mid-stream: immediately the old value, no ramp */
    push(&d, 1000.0f, 0, out);
    assert_float_equal(out[0], 1000.0f, 0.0f);
    push(&d, 1001.0f, 20, out); /* history: ..., 190, 191, 1000, 1001 */
    assert_float_equal(out[0], (float)(3 * DELAY_MAX_TICKS - 1 - 18), 0.0f);
}

static void test_delay_is_clamped_to_history(void **state)
{
    (void)state;
    delay_line_t d;
    delay_line_init(&d);
    float out[DELAY_WIDTH];
    push(&d, 5.0f, 30, out);          /* nothing older than the first sample */
    assert_float_equal(out[0], 5.0f, 0.0f);
    for (int k = 0; k < 2 * DELAY_MAX_TICKS; k++)
        push(&d, (float)k, 1000, out); /* more than the line holds */
    assert_float_equal(out[0], (float)(2 * DELAY_MAX_TICKS - 1 - (DELAY_MAX_TICKS - 1)), 0.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_zero_delay_passes_through),
        cmocka_unit_test(test_delay_returns_the_value_of_k_ticks_ago),
        cmocka_unit_test(test_delay_is_clamped_to_history),
    };
    return cmocka_run_group_tests_name("delay_line", tests, NULL, NULL);
}
