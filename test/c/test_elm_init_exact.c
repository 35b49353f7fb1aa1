/* elm_init's random network against a plain reference written here: the
 * same draws in the documented order (input weights unit-major, then the
 * bias weights per tap, then the readout), quantised to the int8 grid by the
 * rule of elm.c's comment (the smallest power-of-two step with a <= 127 step,
 * nearest integer half away from zero); the state init resets whatever was in
 * the struct before; elm_reset_input_weights clears exactly the weights; the
 * raw-unit path's output is the readout's own prediction on the raw target. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>
#include <errno.h>
#include <math.h>
#include <string.h>

#include "elm.h"
#include "rls.h"
#include "rng.h"
#include "simd.h"

static elm_t g_elm;
static rls_t g_rls;

#define NH 5
#define TAPS 3

static elm_config_t exact_config(void)
{
    elm_config_t c;
    elm_config_default(&c);
    c.taps = TAPS;
    c.hidden = NH;
    c.seed = 7u;
    c.w_in_range = 0.3f;
    c.bias = 0.7f;
    c.w_out_init = 0.2f;
    return c;
}

/* smallest power of two p with a <= 127 p */
static float reference_step(float a)
{
    float p = 1.0f;
    while (127.0f * p < a)
        p *= 2.0f;
    while (127.0f * (p / 2.0f) >= a)
        p /= 2.0f;
    return p;
}

static void test_weights_bias_and_readout_are_the_documented_draws(void **state)
{
    (void)state;
    const elm_config_t c = exact_config();
    memset(&g_elm, 0xff, sizeof(g_elm)); /* garbage: init must set what it uses */
    assert_int_equal(elm_init(&g_elm, &c), 0);
    const int fan_in = TAPS * ELM_NUM_INPUTS;
    const float a = c.w_in_range;
    const float p = reference_step(a);
    assert_true(p == g_elm.w_in_step);
    assert_true(p == 1.0f / 256.0f); /* 127 / 512 = 0.248 < 0.3 <= 127 / 256 = 0.496 */

    rng_t r;
    rng_seed(&r, c.seed);
    int halves = 0;
    for (int n = 0; n < NH; n++) {
        int32_t qsum = 0;
        for (int k = 0; k < fan_in; k++) {
            const float w = rng_uniform(&r, -a, a);
            const long q = lroundf(w / p);
            if (fabsf(w / p) - floorf(fabsf(w / p)) >= 0.5f)
                halves++;
            qsum += (int32_t)q;
            assert_true(elm_input_weight(&g_elm, n, k) == p * (float)q);
        }
        assert_int_equal(g_elm.w_in_qsum[n], qsum);
    }
    assert_true(halves > 0); /* the rounding direction was exercised */
    for (int n = 0; n < NH; n++) {
        float s = 0.0f;
        for (int t = 0; t < TAPS; t++)
            s += rng_uniform(&r, -a, a);
        assert_true(g_elm.b_hidden[n] == c.bias * s);
        assert_true(g_elm.h[n] == 0.0f);
    }
    for (int n = 0; n < NH; n++)
        for (int o = 0; o < ELM_NUM_OUTPUTS; o++)
            assert_true(g_elm.rls.w[(n * RLS_MAX_OUT) + o] == rng_uniform(&r, 0.0f, c.w_out_init));
    for (int o = 0; o < ELM_NUM_OUTPUTS; o++)
        assert_true(g_elm.rls.w[(NH * RLS_MAX_OUT) + o] == 0.0f);
    assert_int_equal(g_elm.ticks, 0);
    assert_int_equal(g_elm.train_ticks, 0);
    assert_int_equal(g_elm.skipped_updates, 0);
    assert_int_equal(g_elm.kernel, (uint8_t)hyq_kernel_best());
}

static void test_steps_for_several_ranges_are_the_smallest_power_of_two(void **state)
{
    (void)state;
    const float ranges[] = { 0.3f, 127.0f / 1024.0f, 127.0f / 1024.0f * 1.001f, 0.05f, 2.0f };
    for (size_t i = 0; i < sizeof ranges / sizeof ranges[0]; i++) {
        elm_config_t c = exact_config();
        c.w_in_range = ranges[i];
        assert_int_equal(elm_init(&g_elm, &c), 0);
        assert_true(g_elm.w_in_step == reference_step(ranges[i]));
    }
}

static void test_reset_clears_exactly_the_input_weights(void **state)
{
    (void)state;
    elm_config_t c = exact_config();
    assert_int_equal(elm_init(&g_elm, &c), 0);
    memset(g_elm.w_in, 0x55, sizeof(g_elm.w_in));
    memset(g_elm.w_in_qsum, 0x55, sizeof(g_elm.w_in_qsum));
    const float b0 = g_elm.b_hidden[0];
    assert_int_equal(elm_reset_input_weights(&g_elm, 0.25f), 0);
    for (size_t i = 0; i < sizeof g_elm.w_in / sizeof g_elm.w_in[0]; i++)
        assert_int_equal(g_elm.w_in[i], 0);
    for (int n = 0; n < ELM_HIDDEN_PAD; n++)
        assert_int_equal(g_elm.w_in_qsum[n], 0);
    assert_true(g_elm.w_in_step == 0.25f);
    assert_true(g_elm.b_hidden[0] == b0);
    /* a finite step that is not a power of two, and non-finite ones */
    assert_int_equal(elm_reset_input_weights(&g_elm, 3.0f), -EINVAL);
    assert_int_equal(elm_reset_input_weights(&g_elm, 0.3f), -EINVAL);
    assert_int_equal(elm_reset_input_weights(&g_elm, INFINITY), -EINVAL);
    assert_int_equal(elm_reset_input_weights(&g_elm, NAN), -EINVAL);
}

static void test_set_weight_keeps_the_integer_sum(void **state)
{
    (void)state;
    elm_config_t c = exact_config();
    assert_int_equal(elm_init(&g_elm, &c), 0);
    const float p = g_elm.w_in_step;
    const int32_t before = g_elm.w_in_qsum[2];
    const float old = elm_input_weight(&g_elm, 2, 4);
    assert_int_equal(elm_set_input_weight(&g_elm, 2, 4, 100.0f * p), 0);
    assert_int_equal(g_elm.w_in_qsum[2], before - (int32_t)lroundf(old / p) + 100);
}

/* Raw units: the output is the readout's prediction on the raw target, and
 * the memory past the configured units and outputs is left alone. */
static void test_raw_targets_reach_the_readout_unchanged(void **state)
{
    (void)state;
    elm_config_t c = exact_config();
    c.scale_targets = 0;
    c.w_out_init = 0.0f;
    memset(&g_elm, 0, sizeof(g_elm));
    assert_int_equal(elm_init(&g_elm, &c), 0);
    assert_int_equal(rls_init(&g_rls, NH, ELM_NUM_OUTPUTS, c.alpha), 0);
    float y[ELM_NUM_OUTPUTS + 1];
    float t[ELM_NUM_OUTPUTS];
    for (int k = 0; k < 20; k++) {
        const float grf[4] = { 100.0f + k, 50.0f, -20.0f * k, 300.0f };
        for (int o = 0; o < ELM_NUM_OUTPUTS; o++)
            t[o] = 3.0f * (float)o - 7.0f + (float)k; /* far outside [-1, 1] */
        y[ELM_NUM_OUTPUTS] = 1234.5f;
        elm_step(&g_elm, grf, t, 1, y);
        float ref[ELM_NUM_OUTPUTS];
        (void)rls_update(&g_rls, g_elm.h, t);
        rls_predict(&g_rls, g_elm.h, ref);
        for (int o = 0; o < ELM_NUM_OUTPUTS; o++)
            assert_true(y[o] == ref[o]);
        assert_true(y[ELM_NUM_OUTPUTS] == 1234.5f);
        for (int n = NH; n < ELM_MAX_HIDDEN; n++) {
            assert_true(g_elm.h[n] == 0.0f);
            assert_true(g_elm.b_hidden[n] == 0.0f);
        }
    }
    assert_int_equal(g_elm.train_ticks, 20);
}

/* Many weights, so that some land within one step of zero on each side,
 * where rounding half away from zero is the rule that decides. */
static void test_small_weights_round_half_away_from_zero(void **state)
{
    (void)state;
    elm_config_t c = exact_config();
    c.taps = 40;
    c.hidden = 40;
    assert_int_equal(elm_init(&g_elm, &c), 0);
    const float p = g_elm.w_in_step;
    rng_t r;
    rng_seed(&r, c.seed);
    int pos = 0, neg = 0;
    for (int n = 0; n < c.hidden; n++) {
        for (int k = 0; k < c.taps * ELM_NUM_INPUTS; k++) {
            const float w = rng_uniform(&r, -c.w_in_range, c.w_in_range);
            const float v = w / p;
            pos += (v >= 0.5f) && (v < 1.0f);
            neg += (v > -1.0f) && (v <= -0.5f);
            assert_true(elm_input_weight(&g_elm, n, k) == p * (float)lroundf(v));
        }
    }
    assert_true(pos > 0 && neg > 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weights_bias_and_readout_are_the_documented_draws),
        cmocka_unit_test(test_steps_for_several_ranges_are_the_smallest_power_of_two),
        cmocka_unit_test(test_small_weights_round_half_away_from_zero),
        cmocka_unit_test(test_reset_clears_exactly_the_input_weights),
        cmocka_unit_test(test_set_weight_keeps_the_integer_sum),
        cmocka_unit_test(test_raw_targets_reach_the_readout_unchanged),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
