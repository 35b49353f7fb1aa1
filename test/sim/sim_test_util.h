/*
 * sim_test_util.h - shared helpers of the simulator tests (test/sim/test_sim_*.c):
 * a default configuration with the URDF from $HYQ_URDF, and the joint PD the
 * tests use to hold a pose (the simulator itself has no controller).
 */
#ifndef SIM_TEST_UTIL_H
#define SIM_TEST_UTIL_H

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include "hyq_sim.h"

/* |a - b| <= eps, printing both values on failure (cmocka 1.1.5 has only a
 * float version).  Needs cmocka.h included before this header. */
#define assert_near(a, b, eps) do { \
        double a_ = (a), b_ = (b); \
        if (!(fabs(a_ - b_) <= (eps))) \
            print_error("%s = %.12g, %s = %.12g, tolerance %g\n", #a, a_, #b, b_, (double)(eps)); \
        assert_true(fabs(a_ - b_) <= (eps)); \
    } while (0)

/* Standing PD of the brief: stiff enough to stand without gravity compensation. */
#define TEST_KP 350.0
#define TEST_KD 15.0

static inline const char *test_urdf(void)
{
    const char *p = getenv("HYQ_URDF");
    return p ? p : "sim_bridge/model/hyq.urdf";
}

static inline world_options_t test_config(void)
{
    world_options_t c;
    world_options_rig(&c);
    c.urdf_path = test_urdf();
    /* Tests set a torque once and step many ticks: the valve watchdog (tested on
     * its own in test_sim_valve_watchdog.c) would take over after 5 ticks. */
    c.valve_watchdog_ticks = 0;
    return c;
}

static inline hyq_sim_t *test_create(const world_options_t *c)
{
    char err[256];
    hyq_sim_t *s = hyq_sim_create(c, err, sizeof err);
    if (!s) fprintf(stderr, "hyq_sim_create: %s\n", err);
    return s;
}

/* A simulator at the standing pose: q_stand gets the pose, st the first state. */
static inline hyq_sim_t *test_create_standing(const world_options_t *c, double q_stand[HYQ_SIM_JOINTS],
                                              hyq_sim_state_t *st)
{
    hyq_sim_t *s = test_create(c);
    hyq_sim_standing_pose(q_stand);
    if (s) hyq_sim_read(s, st);
    return s;
}

static inline void test_pd(const hyq_sim_state_t *st, const double q_ref[HYQ_SIM_JOINTS],
                           double tau[HYQ_SIM_JOINTS])
{
    for (int j = 0; j < HYQ_SIM_JOINTS; ++j)
        tau[j] = TEST_KP * (q_ref[j] - st->q[j]) - TEST_KD * st->qd[j];
}

/* One PD-controlled tick toward q_ref; returns the new state in st. */
static inline void test_pd_tick(hyq_sim_t *s, const double q_ref[HYQ_SIM_JOINTS], hyq_sim_state_t *st)
{
    double tau[HYQ_SIM_JOINTS];
    test_pd(st, q_ref, tau);
    hyq_sim_set_torque(s, tau);
    hyq_sim_step_tick(s);
    hyq_sim_read(s, st);
}

static inline double test_grf_sum(const hyq_sim_state_t *st)
{
    return st->grf_true[0] + st->grf_true[1] + st->grf_true[2] + st->grf_true[3];
}

static inline int test_state_finite(const hyq_sim_state_t *st)
{
    const double *d = (const double *)st;
    for (size_t i = 0; i < sizeof *st / sizeof(double); ++i)
        if (!isfinite(d[i])) return 0;
    return 1;
}

#endif
