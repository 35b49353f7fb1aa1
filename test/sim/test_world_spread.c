/*
 * test_world_spread.c - the world's spread (world_options_draw_spread, issue 11):
 * drawn inside its ranges, the same seed gives the same world bit for bit,
 * other seeds other worlds, each quantity from its own stream, "off" leaves the
 * nominal world, and the simulator really starts in the drawn state.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>
#include <string.h>

#include "sim_test_util.h"

static world_options_t drawn(uint64_t seed)
{
    world_options_t o;
    world_options_default(&o);
    world_options_draw_spread(&o, seed);
    return o;
}

static void assert_in(double v, double lo, double hi)
{
    if (!(v >= lo && v <= hi))
        print_error("%.12g not in [%g, %g]\n", v, lo, hi);
    assert_true(v >= lo && v <= hi);
}

static void spread_stays_inside_its_ranges(void **state)
{
    (void)state;
    world_options_t nominal;
    world_options_default(&nominal);
    for (uint64_t seed = 0; seed < 2000; seed++) {
        const world_options_t o = drawn(seed);
        assert_in(o.friction_mu, WORLD_SPREAD_MU_LO, WORLD_SPREAD_MU_HI);
        assert_in(o.contact_stiffness, WORLD_SPREAD_STIFFNESS_LO, WORLD_SPREAD_STIFFNESS_HI);
        assert_in(o.contact_damping, WORLD_SPREAD_DAMPING_LO, WORLD_SPREAD_DAMPING_HI);
        assert_in(o.grf_noise_std, WORLD_SPREAD_GRF_NOISE_LO * nominal.grf_noise_std,
                  WORLD_SPREAD_GRF_NOISE_HI * nominal.grf_noise_std);
        assert_in(o.init_drop, 0.0, WORLD_SPREAD_DROP_HI);
        assert_in(o.init_roll, -WORLD_SPREAD_TILT_HI, WORLD_SPREAD_TILT_HI);
        assert_in(o.init_pitch, -WORLD_SPREAD_TILT_HI, WORLD_SPREAD_TILT_HI);
        for (int k = 0; k < 3; k++)
            assert_in(o.init_vel[k], -WORLD_SPREAD_VEL_HI, WORLD_SPREAD_VEL_HI);
    }
}

/* The draws cover their ranges: over 2000 seeds each quantity reaches both
 * ends' outer tenth (a constant or a stuck stream would not). */
static void spread_covers_its_ranges(void **state)
{
    (void)state;
    double lo = 1e9, hi = -1e9, vlo = 1e9, vhi = -1e9;
    for (uint64_t seed = 0; seed < 2000; seed++) {
        const world_options_t o = drawn(seed);
        lo = fmin(lo, o.friction_mu);
        hi = fmax(hi, o.friction_mu);
        vlo = fmin(vlo, o.init_vel[2]);
        vhi = fmax(vhi, o.init_vel[2]);
    }
    const double w = WORLD_SPREAD_MU_HI - WORLD_SPREAD_MU_LO;
    assert_true(lo < WORLD_SPREAD_MU_LO + 0.1 * w && hi > WORLD_SPREAD_MU_HI - 0.1 * w);
    assert_true(vlo < -0.8 * WORLD_SPREAD_VEL_HI && vhi > 0.8 * WORLD_SPREAD_VEL_HI);
}

static void same_seed_same_world_other_seed_other_world(void **state)
{
    (void)state;
    const world_options_t a = drawn(7), b = drawn(7), c = drawn(8);
    assert_memory_equal(&a, &b, sizeof(a));
    assert_true(a.friction_mu != c.friction_mu);
    assert_true(a.contact_stiffness != c.contact_stiffness);
    assert_true(a.contact_damping != c.contact_damping);
    assert_true(a.grf_noise_std != c.grf_noise_std);
    assert_true(a.init_drop != c.init_drop && a.init_roll != c.init_roll && a.init_pitch != c.init_pitch);
    /* each quantity its own stream: the three velocity axes differ */
    assert_true(a.init_vel[0] != a.init_vel[1] && a.init_vel[1] != a.init_vel[2]);
    /* and the quantities are not one stream read at one place */
    const double u_mu = (a.friction_mu - WORLD_SPREAD_MU_LO) / (WORLD_SPREAD_MU_HI - WORLD_SPREAD_MU_LO);
    const double u_drop = a.init_drop / WORLD_SPREAD_DROP_HI;
    assert_true(fabs(u_mu - u_drop) > 1e-12);
}

static void spread_off_is_the_nominal_world(void **state)
{
    (void)state;
    world_options_t nominal, o;
    world_options_default(&nominal);
    o = nominal;
    o.spread = 0;
    world_options_draw_spread(&o, 12345);
    nominal.spread = 0;
    assert_memory_equal(&o, &nominal, sizeof(o));
    assert_near(o.friction_mu, WORLD_FRICTION_MU, 0.0);
    assert_near(o.contact_stiffness, WORLD_CONTACT_STIFFNESS, 0.0);
    assert_near(o.contact_damping, WORLD_CONTACT_DAMPING, 0.0);
    assert_near(o.init_drop + o.init_roll + o.init_pitch, 0.0, 0.0);
}

/* The load-cell noise is a factor on the configured std: none stays none. */
static void no_load_cell_noise_stays_none(void **state)
{
    (void)state;
    world_options_t o;
    world_options_default(&o);
    o.grf_noise_std = 0.0;
    world_options_draw_spread(&o, 3);
    assert_near(o.grf_noise_std, 0.0, 0.0);
}

/* The simulator starts in the drawn state: tilted, dropped, moving. */
static void simulator_starts_in_the_drawn_state(void **state)
{
    (void)state;
    world_options_t c = test_config(), flat = test_config();
    c.spread = 1;
    world_options_draw_spread(&c, 5);
    c.grf_noise_std = 0.0;
    hyq_sim_t *s = test_create(&c), *f = test_create(&flat);
    assert_non_null(s);
    assert_non_null(f);
    hyq_sim_state_t st, sf;
    hyq_sim_read(s, &st);
    hyq_sim_read(f, &sf);
    assert_near(st.trunk_rpy[0], c.init_roll, 1e-9);
    assert_near(st.trunk_rpy[1], c.init_pitch, 1e-9);
    for (int k = 0; k < 3; k++)
        assert_near(st.trunk_vel[k], c.init_vel[k], 1e-9);
    /* the lowest foot is init_drop above the ground */
    double lowest = 1e9;
    for (int l = 0; l < HYQ_SIM_FEET; l++) {
        double p[3];
        hyq_sim_foot_pos(s, l, p);
        lowest = fmin(lowest, p[2]);
    }
    double lowest_flat = 1e9;
    for (int l = 0; l < HYQ_SIM_FEET; l++) {
        double p[3];
        hyq_sim_foot_pos(f, l, p);
        lowest_flat = fmin(lowest_flat, p[2]);
    }
    assert_near(lowest - lowest_flat, c.init_drop, 1e-9);
    hyq_sim_destroy(s);
    hyq_sim_destroy(f);
}

/* A softer ground lets a standing foot sink deeper: stiffness reaches ODE. */
static double sink_after_standing(double stiffness)
{
    world_options_t c = test_config();
    c.contact_stiffness = stiffness;
    double q[HYQ_SIM_JOINTS];
    hyq_sim_state_t st;     /* read before the first PD tick (its torques use st) */
    hyq_sim_t *s = test_create_standing(&c, q, &st);
    assert_non_null(s);
    for (int i = 0; i < 500; i++)
        test_pd_tick(s, q, &st);
    double p[3];
    hyq_sim_foot_pos(s, 0, p);
    hyq_sim_destroy(s);
    return p[2];
}

static void contact_stiffness_reaches_the_simulator(void **state)
{
    (void)state;
    const double soft = sink_after_standing(WORLD_SPREAD_STIFFNESS_LO);
    const double hard = sink_after_standing(WORLD_SPREAD_STIFFNESS_HI);
    /* ~200 N on a foot: 0.4 mm at 5e5 N/m, 0.1 mm at 2e6 N/m */
    assert_true(soft < hard - 1e-4);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(spread_stays_inside_its_ranges),
        cmocka_unit_test(spread_covers_its_ranges),
        cmocka_unit_test(same_seed_same_world_other_seed_other_world),
        cmocka_unit_test(spread_off_is_the_nominal_world),
        cmocka_unit_test(no_load_cell_noise_stays_none),
        cmocka_unit_test(simulator_starts_in_the_drawn_state),
        cmocka_unit_test(contact_stiffness_reaches_the_simulator),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
