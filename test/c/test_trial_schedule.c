/* The trial schedule: phases, who drives, the closing-phase alternation. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include "trial_schedule.h"

static const trial_schedule_t S = { .train_ticks = 1000, .closing_ticks = 500, .test_ticks = 300,
                                    .warmup_ticks = 100, .block = 10 };

static void test_phases_and_drivers(void **state)
{
    (void)state;
    trial_tick_t t = trial_schedule_at(&S, 0);
    assert_int_equal(t.phase, PHASE_TRAINING);
    assert_false(t.net_runs);
    assert_false(t.train);
    assert_false(t.net_drives);
    t = trial_schedule_at(&S, 100);
    assert_true(t.net_runs);
    assert_true(t.train);
    assert_false(t.net_drives);
    t = trial_schedule_at(&S, 999);
    assert_int_equal(t.phase, PHASE_TRAINING);
    t = trial_schedule_at(&S, 1000);
    assert_int_equal(t.phase, PHASE_CLOSING);
    assert_true(t.net_drives);
    t = trial_schedule_at(&S, 1500);
    assert_int_equal(t.phase, PHASE_TESTING);
    assert_true(t.net_drives);
    assert_false(t.train);
    t = trial_schedule_at(&S, 1800);
    assert_int_equal(t.phase, PHASE_DONE);
    assert_false(t.net_drives);
}

/* The trained share of each 10-tick block falls linearly from 10 to 0. */
static void test_closing_alternation_is_a_linear_ramp(void **state)
{
    (void)state;
    int trained_total = 0;
    for (uint32_t b = 0; b < 50; b++) {
        int trained = 0;
        for (uint32_t k = 0; k < 10; k++) {
            trial_tick_t t = trial_schedule_at(&S, 1000 + 10 * b + k);
            trained += t.train;
            /* the trained ticks come first in the block */
            if (k > 0 && t.train)
                assert_true(trial_schedule_at(&S, 1000 + 10 * b + k - 1).train);
        }
        /* w = 10 b / 500 at the block start: ceil(10 (1 - w)) ticks train, within one tick */
        double expect = 10.0 * (1.0 - (10.0 * b) / 500.0);
        assert_true(trained <= (int)expect + 1 && trained >= (int)expect - 1);
        trained_total += trained;
    }
    assert_true(trial_schedule_at(&S, 1000).train);
    assert_false(trial_schedule_at(&S, 1499).train);
    /* about half of the closing phase trains */
    assert_in_range(trained_total, 230, 280);
}

static void test_zero_length_training(void **state)
{
    (void)state;
    const trial_schedule_t z = { .train_ticks = 0, .closing_ticks = 0, .test_ticks = 100,
                                 .warmup_ticks = 0, .block = 10 };
    trial_tick_t t = trial_schedule_at(&z, 0);
    assert_int_equal(t.phase, PHASE_TESTING);
    assert_true(t.net_drives);
    assert_false(t.train);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_phases_and_drivers),
        cmocka_unit_test(test_closing_alternation_is_a_linear_ramp),
        cmocka_unit_test(test_zero_length_training),
    };
    return cmocka_run_group_tests_name("trial_schedule", tests, NULL, NULL);
}
