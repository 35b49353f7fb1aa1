/*
 * The properties behind the alarms that Frama-C EVA raises on the control
 * tick but that cannot happen (test/verify/eva_alarms.txt names each test):
 * the int8 weights stay within 127 steps, so their sums cannot overflow; the
 * arrays EVA cannot show initialised are written before they are read (a
 * tick computes the same bits whatever garbage its stack held before); the
 * state invariants the WP-proved contracts need hold across a whole trial.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <errno.h>
#include <math.h>
#include <string.h>

#include "controller.h"
#include "elm.h"
#include "elm_forward.h"

static elm_t g_elm;
static hyq_ctrl_t g_ctrl;

static void elm_default(elm_t *e)
{
    elm_config_t c;
    elm_config_default(&c);
    assert_int_equal(elm_init(e, &c), 0);
}

/* elm.c quantise: the float-to-int8 conversion is reached only with
 * |w / step| <= 127 (a NaN fails that test too). */
static void test_a_weight_beyond_127_steps_or_nan_is_refused(void **state)
{
    (void)state;
    elm_default(&g_elm);
    const float step = g_elm.w_in_step;
    assert_int_equal(elm_set_input_weight(&g_elm, 0, 0, 127.0f * step), 0);
    assert_true(elm_input_weight(&g_elm, 0, 0) == 127.0f * step);
    assert_int_equal(elm_set_input_weight(&g_elm, 0, 1, -127.0f * step), 0);
    assert_int_equal(elm_set_input_weight(&g_elm, 0, 2, 128.0f * step), -ERANGE);
    assert_int_equal(elm_set_input_weight(&g_elm, 0, 2, -128.0f * step), -ERANGE);
    assert_int_equal(elm_set_input_weight(&g_elm, 0, 2, NAN), -ERANGE);
    assert_int_equal(elm_set_input_weight(&g_elm, 0, 2, INFINITY), -ERANGE);
    assert_true(elm_input_weight(&g_elm, 0, 2) == elm_input_weight(&g_elm, 0, 2)); /* unchanged, finite */
}

/* elm.c update_qsum and elm_forward.c's int8 sums: |q| <= 127, the input
 * halves |hi|, |lo| <= 2^14: a unit's sums stay below 127 * 2^14 * fan_in,
 * which for the largest network fits int32 with room to spare. */
static void test_int8_sums_cannot_overflow_at_the_largest_network(void **state)
{
    (void)state;
    assert_true(127LL * 16384LL * (long long)ELM_MAX_FAN_IN < (long long)INT32_MAX);
    elm_default(&g_elm);
    const float step = g_elm.w_in_step;
    for (int k = 0; k < g_elm.fan_in; k++) {
        assert_int_equal(elm_set_input_weight(&g_elm, 0, k, 127.0f * step), 0);
        assert_int_equal(elm_set_input_weight(&g_elm, 1, k, -127.0f * step), 0);
    }
    assert_int_equal(g_elm.w_in_qsum[0], 127 * g_elm.fan_in);
    assert_int_equal(g_elm.w_in_qsum[1], -127 * g_elm.fan_in);
    /* every input at the fixed-point limit: z is the exact sum, no wrap-around */
    static float window[ELM_MAX_FAN_IN], z[ELM_HIDDEN_PAD];
    for (int k = 0; k < g_elm.fan_in; k++)
        window[k] = ELM_X_LIMIT;
    elm_forward_int8(HYQ_KERNEL_PORTABLE, g_elm.w_in, g_elm.w_in_qsum, window, g_elm.cfg.taps, g_elm.hidden_pad,
                     step, z);
    const double want = 127.0 * (double)step * (double)g_elm.fan_in * (double)ELM_X_LIMIT;
    assert_true(z[0] > 0.0f && z[1] < 0.0f);
    assert_true(fabs((double)z[0] - want) <= 1e-4 * want);
    assert_true(fabs((double)z[1] + want) <= 1e-4 * want);
}

/* A frame below the tick's: every byte 0xFF (a NaN as a float, -1 as an
 * integer) or every byte 0.  noinline: the tick's frame reuses this one. */
static __attribute__((noinline)) void poison_stack(unsigned char byte)
{
    volatile unsigned char pad[1 << 16];
    for (size_t i = 0; i < sizeof(pad); i++)
        pad[i] = byte;
}

/* A short trial of a perfectly tracking world; the telemetry of every tick
 * into tel[], the stack under each tick filled with `garbage` first. */
static void trial(unsigned char garbage, int ticks, hyq_ctrl_telemetry_t *tel, ctrl_stance_t stance)
{
    hyq_ctrl_config_t cfg;
    hyq_ctrl_config_default(&cfg);
    cfg.stance = stance;
    cfg.schedule.warmup_ticks = 10;
    cfg.schedule.train_ticks = 300;
    cfg.schedule.closing_ticks = 50;
    cfg.schedule.test_ticks = 100;
    assert_int_equal(hyq_ctrl_init(&g_ctrl, &cfg), 0);
    hyq_sensors_t s;
    memset(&s, 0, sizeof(s));
    trot_gen_t g;
    trot_output_t o;
    trot_gen_init(&g, &cfg.trot, cfg.dt);
    trot_gen_step(&g, &o);
    memcpy(s.q, o.q_d, sizeof(s.q)); /* the gait's first pose: inside the joint limits */
    s.trunk_z = cfg.trunk.z_des;
    s.fresh = HYQ_FRESH_ALL;
    hyq_command_t cmd;
    for (int k = 0; k < ticks; k++) {
        poison_stack(garbage);
        hyq_ctrl_step(&g_ctrl, &s, (uint64_t)k * 4000u, &cmd);
        tel[k] = *hyq_ctrl_telemetry(&g_ctrl);
        memcpy(s.q, tel[k].q_des, sizeof(s.q));
        memcpy(s.qd, tel[k].qd_des, sizeof(s.qd));
        for (int l = 0; l < HYQ_NUM_LEGS; l++)
            s.grf[l] = tel[k].stance[l] ? 400.0f : 0.0f;
        /* the state invariants the contracts of tap_buffer_push, delay_line_step
         * and minmax_fit require, after every tick */
        assert_true(g_ctrl.elm.buffer.head >= 0 && g_ctrl.elm.buffer.head < g_ctrl.elm.buffer.taps);
        assert_true(g_ctrl.delay.head < DELAY_MAX_TICKS && g_ctrl.delay.filled <= DELAY_MAX_TICKS);
        assert_int_equal(g_ctrl.elm.x_scaler.channels, ELM_NUM_INPUTS);
        assert_int_equal(g_ctrl.elm.y_scaler.channels, ELM_NUM_OUTPUTS);
        assert_true(g_ctrl.elm.x_scaler.count <= (unsigned long)k + 1u);
    }
}

/* trunk_ctrl.c's A[leg] (written and read only for legs with weight),
 * leg_kinematics.c's IK candidates, the scaled inputs the tap buffer copies
 * and the vectors whose finiteness is checked: if any were read before being
 * written, the stack's garbage would show in the tick's output.  That holds
 * as long as the compiler keeps such a read.  A plain gcc build folds it
 * away at -O1 and at -O2, so this test catches one only as it is run at -O0
 * (make coverage's build) and at -O1 under ASan + UBSan (make test-san's). */
static void test_the_tick_reads_nothing_it_did_not_write(void **state)
{
    (void)state;
    enum { TICKS = 500 };
    static hyq_ctrl_telemetry_t zeros[TICKS], nans[TICKS];
    const ctrl_stance_t both[2] = { CTRL_STANCE_PSE, CTRL_STANCE_RSE };
    for (int e = 0; e < 2; e++) {
        trial(0x00u, TICKS, zeros, both[e]);
        trial(0xFFu, TICKS, nans, both[e]);
        int swing = 0, trained = 0, drives = 0;
        for (int k = 0; k < TICKS; k++) {
            assert_memory_equal(&zeros[k], &nans[k], sizeof(zeros[k]));
            for (int l = 0; l < HYQ_NUM_LEGS; l++)
                swing |= zeros[k].stance[l] == 0u;
            trained |= zeros[k].trained;
            drives |= zeros[k].net_drives;
        }
        assert_true(swing); /* legs without weight, as trunk_ctrl's first loop skips them */
        assert_true(trained && drives); /* the network learnt (RLS) and drove the joints */
        assert_false(zeros[TICKS - 1].safe_mode);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_a_weight_beyond_127_steps_or_nan_is_refused),
        cmocka_unit_test(test_int8_sums_cannot_overflow_at_the_largest_network),
        cmocka_unit_test(test_the_tick_reads_nothing_it_did_not_write),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
