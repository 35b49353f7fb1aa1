/* test_elm_hidden.c - the random tanh layer: hand-computed values, the
 * weights' seed / scale, the folded bias input, the binarised input stage. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>

#include "elm.h"
#include "elm_test_synth.h"

static elm_t e1, e2;

static void small_config(elm_config_t *c)
{
    elm_config_default(c);
    c->taps = 2;
    c->hidden = 3;
}

/* h = tanh(b + W x) with weights and window written by hand. */
static void test_hidden_matches_hand_computed(void **state)
{
    (void)state;
    elm_config_t c;
    small_config(&c);
    assert_int_equal(elm_init(&e1, &c), 0);
    /* Weights that both forms hold exactly (int8: multiples of 1/32, <= 127 of them).
     * unit 0: all weights 0.125; unit 1: +0.5 on even k, -0.25 on odd k; unit 2: only k = 7 */
    assert_int_equal(elm_reset_input_weights(&e1, 1.0f / 32.0f), 0);
    for (int k = 0; k < 8; k++) {
        assert_int_equal(elm_set_input_weight(&e1, 0, k, 0.125f), 0);
        assert_int_equal(elm_set_input_weight(&e1, 1, k, (k % 2) ? -0.25f : 0.5f), 0);
        assert_int_equal(elm_set_input_weight(&e1, 2, k, k == 7 ? 2.0f : 0.0f), 0);
    }
    e1.b_hidden[0] = 0.0f;
    e1.b_hidden[1] = 0.0f;
    e1.b_hidden[2] = -0.5f;
    const float x[8] = {1.0f, -1.0f, 0.5f, 0.0f, 0.0f, 1.5f, 0.0f, 0.25f};
    float h[3];
    elm_hidden_from_window(&e1, x, h);
    /* unit 0: 0.125 * (1 - 1 + 0.5 + 1.5 + 0.25) = 0.28125
     * unit 1: 0.5 * (1 + 0.5 + 0 + 0) - 0.25 * (-1 + 0 + 1.5 + 0.25) = 0.75 - 0.1875 = 0.5625
     * unit 2: -0.5 + 2 * 0.25 = 0 */
    assert_float_equal(h[0], tanhf(0.28125f), 1e-6f);
    assert_float_equal(h[1], tanhf(0.5625f), 1e-6f);
    assert_float_equal(h[2], 0.0f, 1e-6f);
}

/* The same through elm_step: scaled GRFs enter the buffer newest first. */
static void test_step_feeds_scaled_buffer(void **state)
{
    (void)state;
    elm_config_t c;
    small_config(&c);
    elm_init(&e1, &c);
    assert_int_equal(elm_reset_input_weights(&e1, 1.0f / 64.0f), 0);
    for (int k = 0; k < 8; k++)
        for (int n = 0; n < 3; n++)
            assert_int_equal(elm_set_input_weight(&e1, n, k, (n == 0 && k == 0) ? 1.0f : (n == 1 && k == 4) ? 1.0f : 0.0f), 0);
    float y[16], t[16] = {0};
    const float g0[4] = {0.0f, 0.0f, 0.0f, 0.0f}, g1[4] = {400.0f, 0.0f, 0.0f, 0.0f};
    elm_step(&e1, g0, t, 1, y);            /* zero range yet: buffered as the mid-point 0 */
    elm_step(&e1, g1, t, 1, y);            /* LF range now 0..400 N: 400 -> +1.5 */
    assert_float_equal(e1.h[0], tanhf(1.5f), 1e-6f);   /* newest LF */
    assert_float_equal(e1.h[1], 0.0f, 1e-6f);          /* LF one tick ago */
    elm_step(&e1, g0, t, 1, y);
    assert_float_equal(e1.h[0], tanhf(-1.5f), 1e-6f);  /* 0 N -> -1.5 */
    assert_float_equal(e1.h[1], tanhf(1.5f), 1e-6f);   /* values keep the scale of their tick */
    assert_float_equal(e1.h[2], 0.0f, 0.0f);
}

static void test_weights_reproducible_and_scaled(void **state)
{
    (void)state;
    elm_config_t c;
    elm_config_default(&c);
    elm_init(&e1, &c);
    elm_init(&e2, &c);
    const float a = sqrtf(3.0f / 320.0f) / 1.5f;   /* automatic scale, gain 1 */
    const float amax = a + 0.5f * e1.w_in_step;    /* int8: rounded to the nearest step */
    double sum2 = 0.0;
    for (int n = 0; n < 80; n++)
        for (int k = 0; k < 320; k++) {
            float w = elm_input_weight(&e1, n, k);
            assert_float_equal(w, elm_input_weight(&e2, n, k), 0.0f);
            assert_true(w >= -amax && w <= amax);
            sum2 += (double)w * (double)w;
        }
    /* Var of U[-a, a) is a^2 / 3. */
    assert_float_equal(sum2 / (80.0 * 320.0), (double)(a * a) / 3.0, 0.05 * (double)(a * a) / 3.0);
    c.seed = 13u;
    elm_init(&e2, &c);
    int differ = 0;
    for (int k = 0; k < 320; k++)
        differ += elm_input_weight(&e1, 0, k) != elm_input_weight(&e2, 0, k);
    assert_true(differ > 300);
    /* The original code's U[-0.5, 0.5) stays reachable. */
    c.w_in_range = 0.5f;
    elm_init(&e2, &c);
    float wmax = 0.0f;
    for (int k = 0; k < 320; k++)
        wmax = fmaxf(wmax, fabsf(elm_input_weight(&e2, 5, k)));
    assert_true(wmax > 0.45f && wmax <= 0.5f + 0.5f * e2.w_in_step);
}

/* Default scale: on a trot the tanh units work in their graded range. */
static void test_default_scale_does_not_saturate(void **state)
{
    (void)state;
    elm_config_t c;
    elm_config_default(&c);
    elm_init(&e1, &c);
    c.w_in_range = 0.5f;                        /* original scale: saturates */
    elm_init(&e2, &c);
    uint32_t ns = 7;
    float g[4], t[16], y[16];
    long sat1 = 0, sat2 = 0, cnt = 0;
    for (long k = 0; k < 2500; k++) {
        synth_trot(k, 5.0, &ns, g, t);
        elm_step(&e1, g, t, 1, y);
        elm_step(&e2, g, t, 1, y);
        if (k < 500)
            continue;
        for (int n = 0; n < 80; n++) {
            sat1 += fabsf(e1.h[n]) > 0.99f;
            sat2 += fabsf(e2.h[n]) > 0.99f;
        }
        cnt += 80;
    }
    assert_true((double)sat1 / (double)cnt < 0.05);
    assert_true((double)sat2 / (double)cnt > 0.5);
}

static void test_bias_is_folded_into_hidden_bias(void **state)
{
    (void)state;
    elm_config_t c;
    elm_config_default(&c);
    elm_init(&e1, &c);
    for (int n = 0; n < 80; n++)
        assert_float_equal(e1.b_hidden[n], 0.0f, 0.0f);
    c.bias = 0.5f;
    elm_init(&e2, &c);
    int nonzero = 0;
    for (int n = 0; n < 80; n++)
        nonzero += fabsf(e2.b_hidden[n]) > 0.0f;
    assert_int_equal(nonzero, 80);
    /* The GRF weights are drawn first, so adding a bias leaves them unchanged. */
    assert_float_equal(elm_input_weight(&e1, 79, 319), elm_input_weight(&e2, 79, 319), 0.0f);
}

static void test_binarizer(void **state)
{
    (void)state;
    grf_binarizer_t b;
    assert_int_equal(grf_binarizer_init(&b, 0, 60.0f, 60.0f), -EINVAL);
    assert_int_equal(grf_binarizer_init(&b, 3, 60.0f, 60.0f), 0);
    float out[4];
    /* mean of the last 3 (history starts at 0): 100/3, 200/3, 100, 200/3 on channel 0 */
    const float seq[5] = {100.0f, 100.0f, 100.0f, 0.0f, NAN};
    const float want[5] = {0.0f, 60.0f, 60.0f, 60.0f, 0.0f};
    for (int k = 0; k < 5; k++) {
        const float g[4] = {seq[k], 500.0f, 59.0f, -100.0f};
        grf_binarizer_step(&b, g, out);
        assert_float_equal(out[0], want[k], 0.0f);
        assert_float_equal(out[2], 0.0f, 0.0f);
        assert_float_equal(out[3], 0.0f, 0.0f);
    }
    assert_float_equal(out[1], 60.0f, 0.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_hidden_matches_hand_computed),
        cmocka_unit_test(test_step_feeds_scaled_buffer),
        cmocka_unit_test(test_weights_reproducible_and_scaled),
        cmocka_unit_test(test_default_scale_does_not_saturate),
        cmocka_unit_test(test_bias_is_folded_into_hidden_bias),
        cmocka_unit_test(test_binarizer),
    };
    return cmocka_run_group_tests_name("elm_hidden", tests, NULL, NULL);
}
