/* test_elm_train.c - elm_step as the controller uses it: config checks,
 * the train / predict switch, and learning a synthetic trot (GRF -> joint
 * references) well enough to predict it afterwards. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "elm.h"
#include "elm_test_synth.h"

static elm_t e, snap;

static void test_config_checks(void **state)
{
    (void)state;
    elm_config_t c;
    elm_config_default(&c);
    assert_int_equal(c.taps, 80);
    assert_int_equal(c.hidden, 80);
    assert_int_equal(c.input_mode, ELM_INPUT_GRF);
    assert_int_equal(elm_init(&e, &c), 0);
    elm_config_t b = c; b.taps = ELM_MAX_TAPS + 1;     assert_int_equal(elm_init(&e, &b), -EINVAL);
    b = c; b.hidden = 0;                                assert_int_equal(elm_init(&e, &b), -EINVAL);
    b = c; b.alpha = -1.0f;                             assert_int_equal(elm_init(&e, &b), -EINVAL);
    b = c; b.input_mode = (elm_input_mode_t)7;          assert_int_equal(elm_init(&e, &b), -EINVAL);
    b = c; b.binary_window = GRF_BIN_MAX_WINDOW + 1;    assert_int_equal(elm_init(&e, &b), -EINVAL);
    b = c; b.input_lo = 2.0f;                           assert_int_equal(elm_init(&e, &b), -EINVAL);
    b = c; b.w_in_gain = 0.0f;                          assert_int_equal(elm_init(&e, &b), -EINVAL);
    b = c; b.taps = 3; b.hidden = 5;                    assert_int_equal(elm_init(&e, &b), 0);
}

/* Predict ticks change nothing but the buffer/hidden state; train ticks learn. */
static void test_train_predict_switch(void **state)
{
    (void)state;
    elm_config_t c;
    elm_config_default(&c);
    elm_init(&e, &c);
    uint32_t ns = 5;
    float g[4], y[16], yh[16];
    for (long k = 0; k < 500; k++) {
        synth_trot(k, 5.0, &ns, g, y);
        elm_step(&e, g, y, 1, yh);
    }
    assert_int_equal(e.train_ticks, 500);
    snap = e;
    for (long k = 500; k < 600; k++) {
        synth_trot(k, 5.0, &ns, g, y);
        const float huge[4] = {5000.0f, -300.0f, 1e6f, 0.0f};   /* out of the fitted range */
        elm_step(&e, (k % 2) ? g : huge, NULL, 0, yh);
        for (int o = 0; o < 16; o++)
            assert_true(isfinite(yh[o]));
    }
    assert_memory_equal(e.rls.w, snap.rls.w, sizeof e.rls.w);
    assert_memory_equal(e.rls.d, snap.rls.d, sizeof e.rls.d);
    assert_memory_equal(e.rls.u, snap.rls.u, sizeof e.rls.u);
    assert_memory_equal(&e.x_scaler, &snap.x_scaler, sizeof e.x_scaler);
    assert_memory_equal(&e.y_scaler, &snap.y_scaler, sizeof e.y_scaler);
    assert_int_equal(e.train_ticks, 500);
    /* One training tick: W moves; its output is the a-posteriori prediction,
     * closer to the target than the a-priori one. */
    synth_trot(600, 5.0, &ns, g, y);
    snap = e;
    float prior[16];
    elm_step(&snap, g, NULL, 0, prior);
    elm_step(&e, g, y, 1, yh);
    double eprior = 0.0, epost = 0.0;
    for (int o = 0; o < 16; o++) {
        eprior += (prior[o] - y[o]) * (prior[o] - y[o]);
        epost += (yh[o] - y[o]) * (yh[o] - y[o]);
    }
    assert_true(epost < eprior);
    assert_int_equal(e.train_ticks, 501);
    /* A non-finite target skips the update instead of poisoning W. */
    y[3] = NAN;
    snap = e;
    elm_step(&e, g, y, 1, yh);
    assert_memory_equal(e.rls.w, snap.rls.w, sizeof e.rls.w);
    assert_int_equal(e.skipped_updates, 1);
}

static double trot_nrmse(elm_config_t *c, double train_s, double test_s)
{
    assert_int_equal(elm_init(&e, c), 0);
    uint32_t ns = 11;
    float g[4], y[16], yh[16];
    const long ntrain = (long)(train_s * SYNTH_TICK_HZ), ntot = ntrain + (long)(test_s * SYNTH_TICK_HZ);
    synth_nrmse_t m = {0};
    for (long k = 0; k < ntot; k++) {
        synth_trot(k, 5.0, &ns, g, y);
        elm_step(&e, g, k < ntrain ? y : NULL, k < ntrain, yh);
        if (k >= ntrain)
            synth_nrmse_add(&m, y, yh, 16);
    }
    return synth_nrmse(&m);
}

static void test_learns_synthetic_trot(void **state)
{
    (void)state;
    elm_config_t c;
    elm_config_default(&c);
    double grf = trot_nrmse(&c, 30.0, 30.0);
    c.input_mode = ELM_INPUT_GRF_BINARY;     /* the original robot variant */
    c.bias = 0.5f;
    double bin = trot_nrmse(&c, 30.0, 30.0);
    printf("# synthetic trot, 30 s training, NRMSE over the next 30 s: grf %.4f, grf-binary %.4f\n",
           grf, bin);
    assert_true(grf < 0.05);
    assert_true(bin < 0.05);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_config_checks),
        cmocka_unit_test(test_train_predict_switch),
        cmocka_unit_test(test_learns_synthetic_trot),
    };
    return cmocka_run_group_tests_name("elm_train", tests, NULL, NULL);
}
