/*
 * test_trunk_reference.c - firmware/trunk_ctrl.c tick by tick against a plain
 * float64 implementation of docs/reference/controllers.md §7 written here
 * (weight ramp, wrench, integral, damped least squares, force clamps,
 * tau = -J^T R_hb^T f), over stance sequences that leave the weights part-way,
 * with every clamp and the yaw wrap driven at and around its boundary.  The
 * leg geometry (FK, Jacobian) is leg_kinematics.c's, tested on its own.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <math.h>
#include <string.h>
#include <cmocka.h>

#include "hyq_robot_params.h"
#include "hyq_timing.h"
#include "leg_kinematics.h"
#include "standing_pose.h"
#include "trunk_ctrl.h"

#define DT HYQ_TICK_S_F
#define PI_F 3.14159265358979f

typedef struct {
    double weight[HYQ_NUM_LEGS];
    double rpy_int[3];
    double w[6];
    double f_foot[HYQ_NUM_LEGS][3];
    double tau[HYQ_NUM_JOINTS];
    int failed;
} ref_t;

static void rot(double r, double p, double y, double R[3][3])
{
    const double cr = cos(r), sr = sin(r), cp = cos(p), sp = sin(p), cy = cos(y), sy = sin(y);
    const double Rx[3][3] = { { 1, 0, 0 }, { 0, cr, -sr }, { 0, sr, cr } };
    const double Ry[3][3] = { { cp, 0, sp }, { 0, 1, 0 }, { -sp, 0, cp } };
    const double Rz[3][3] = { { cy, -sy, 0 }, { sy, cy, 0 }, { 0, 0, 1 } };
    double T[3][3];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            T[i][j] = 0.0;
            for (int k = 0; k < 3; ++k) T[i][j] += Ry[i][k] * Rx[k][j];
        }
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
            R[i][j] = 0.0;
            for (int k = 0; k < 3; ++k) R[i][j] += Rz[i][k] * T[k][j];
        }
}

/* Solves M x = b (6x6 SPD, full M) by Gauss-Jordan with partial pivoting. */
static void solve6(double M[6][6], double b[6], double x[6])
{
    for (int c = 0; c < 6; ++c) {
        int piv = c;
        for (int r = c + 1; r < 6; ++r) if (fabs(M[r][c]) > fabs(M[piv][c])) piv = r;
        for (int k = 0; k < 6; ++k) { const double t = M[c][k]; M[c][k] = M[piv][k]; M[piv][k] = t; }
        { const double t = b[c]; b[c] = b[piv]; b[piv] = t; }
        for (int r = 0; r < 6; ++r) {
            if (r == c) continue;
            const double f = M[r][c] / M[c][c];
            for (int k = 0; k < 6; ++k) M[r][k] -= f * M[c][k];
            b[r] -= f * b[c];
        }
    }
    for (int c = 0; c < 6; ++c) x[c] = b[c] / M[c][c];
}

/* The wrap of the yaw error, as the controller defines it (float). */
static float wrap(float a)
{
    if (!(fabsf(a) <= 3.0f * PI_F)) a = remainderf(a, 2.0f * PI_F);
    if (a > PI_F) a -= 2.0f * PI_F;
    if (a < -PI_F) a += 2.0f * PI_F;
    return a;
}

static void ref_step(ref_t *r, const trunk_params_t *p, double dt, const hyq_sensors_t *s,
                     const uint8_t st[HYQ_NUM_LEGS])
{
    const double step = (p->ramp_s > 0.0f) ? dt / (double)p->ramp_s : 1.0;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        const double w = r->weight[leg] + (st[leg] ? step : -step);
        r->weight[leg] = w > 1.0 ? 1.0 : (w < 0.0 ? 0.0 : w);
    }
    double Rhb[3][3], Rwh[3][3], om[3];
    rot((double)s->trunk_rpy[0], (double)s->trunk_rpy[1], 0.0, Rhb);
    rot(0.0, 0.0, (double)s->trunk_rpy[2], Rwh);
    for (int i = 0; i < 3; ++i) {
        om[i] = 0.0;
        for (int k = 0; k < 3; ++k) om[i] += Rhb[i][k] * (double)s->trunk_omega[k];
    }
    r->w[0] = r->w[1] = 0.0;
    r->w[2] = (double)p->mass * (double)p->g + (double)p->kp_z * ((double)p->z_des - (double)s->trunk_z)
            - (double)p->kd_z * (double)s->trunk_zd;
    for (int k = 0; k < 3; ++k) {
        double e = (double)p->rpy_des[k] - (double)s->trunk_rpy[k];
        if (k == 2) e = (double)wrap(p->rpy_des[k] - s->trunk_rpy[k]);
        if (p->ki_rpy[k] > 0.0f) {
            const double i = r->rpy_int[k] + (double)p->ki_rpy[k] * e * dt, m = (double)p->int_max;
            r->rpy_int[k] = i > m ? m : (i < -m ? -m : i);
        }
        r->w[3 + k] = (double)p->kp_rpy[k] * e - (double)p->kd_rpy[k] * om[k] + r->rpy_int[k];
    }
    double A[HYQ_NUM_LEGS][6][3] = { { { 0 } } }, M[6][6];
    int active = 0;
    for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j) M[i][j] = (i == j) ? (double)p->lambda * (double)p->lambda : 0.0;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        if (!(r->weight[leg] > 0.0)) continue;
        ++active;
        float foot[3];
        leg_fk(leg, &s->q[HYQ_JIDX(leg, 0)], foot);
        double rel[3], rh[3];
        for (int k = 0; k < 3; ++k) rel[k] = (double)foot[k] - (double)p->com_offset[k];
        for (int i = 0; i < 3; ++i) {
            rh[i] = 0.0;
            for (int k = 0; k < 3; ++k) rh[i] += Rhb[i][k] * rel[k];
        }
        for (int i = 0; i < 3; ++i) A[leg][i][i] = 1.0;
        /* [r]x: the moment r x f. */
        A[leg][3][1] = -rh[2]; A[leg][3][2] = rh[1];
        A[leg][4][0] = rh[2];  A[leg][4][2] = -rh[0];
        A[leg][5][0] = -rh[1]; A[leg][5][1] = rh[0];
        for (int i = 0; i < 6; ++i)
            for (int j = 0; j < 6; ++j)
                for (int k = 0; k < 3; ++k) M[i][j] += r->weight[leg] * A[leg][i][k] * A[leg][j][k];
    }
    memset(r->f_foot, 0, sizeof r->f_foot);
    memset(r->tau, 0, sizeof r->tau);
    r->failed = 0;
    if (active == 0) return;
    double y[6], b[6];
    memcpy(b, r->w, sizeof b);
    solve6(M, b, y);
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        if (!(r->weight[leg] > 0.0)) continue;
        double f[3];
        for (int k = 0; k < 3; ++k) {
            f[k] = 0.0;
            for (int i = 0; i < 6; ++i) f[k] += A[leg][i][k] * y[i];
            f[k] *= r->weight[leg];
        }
        const double fzmax = (double)p->fz_max, mu = (double)p->mu;
        f[2] = f[2] < 0.0 ? 0.0 : (f[2] > fzmax ? fzmax : f[2]);
        const double ft = sqrt(f[0] * f[0] + f[1] * f[1]);
        if (ft > mu * f[2]) {
            const double k = ft > 0.0 ? mu * f[2] / ft : 0.0;
            f[0] *= k;
            f[1] *= k;
        }
        double fb[3];
        for (int i = 0; i < 3; ++i) fb[i] = Rhb[0][i] * f[0] + Rhb[1][i] * f[1] + Rhb[2][i] * f[2];
        float J[3][3];
        leg_jacobian(leg, &s->q[HYQ_JIDX(leg, 0)], J);
        for (int j = 0; j < 3; ++j)
            r->tau[HYQ_JIDX(leg, j)] = -((double)J[0][j] * fb[0] + (double)J[1][j] * fb[1] + (double)J[2][j] * fb[2]);
        for (int i = 0; i < 3; ++i) r->f_foot[leg][i] = Rwh[i][0] * f[0] + Rwh[i][1] * f[1] + Rwh[i][2] * f[2];
    }
}

static void near(float got, double want, double scale)
{
    const double tol = 2e-4 * scale + 1e-4;
    if (!(fabs((double)got - want) <= tol)) fail_msg("got %.9g, want %.9g (tol %.3g)", (double)got, want, tol);
}

static void check_same(const trunk_ctrl_t *t, const ref_t *r, const float tau[HYQ_NUM_JOINTS])
{
    double fs = 1.0, ws = 1.0, ts = 1.0;
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg)
        for (int k = 0; k < 3; ++k) fs = fmax(fs, fabs(r->f_foot[leg][k]));
    for (int k = 0; k < 6; ++k) ws = fmax(ws, fabs(r->w[k]));
    for (int j = 0; j < HYQ_NUM_JOINTS; ++j) ts = fmax(ts, fabs(r->tau[j]));
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        near(t->weight[leg], r->weight[leg], 1e-3);
        for (int k = 0; k < 3; ++k) near(t->f_foot[leg][k], r->f_foot[leg][k], fs);
    }
    for (int k = 0; k < 6; ++k) near(t->w_des[k], r->w[k], ws);
    for (int k = 0; k < 3; ++k) near(t->rpy_int[k], r->rpy_int[k], 1.0);
    for (int j = 0; j < HYQ_NUM_JOINTS; ++j) near(tau[j], r->tau[j], ts);
    assert_int_equal(t->solve_failed, r->failed);
}

static void sensors(hyq_sensors_t *s, const float rpy[3], const float om[3], float dz, float zd)
{
    memset(s, 0, sizeof *s);
    const float q[HYQ_NUM_JOINTS] = HYQ_STANDING_POSE_INIT;
    memcpy(s->q, q, sizeof q);
    /* Each leg a little off the pose, so no two feet mirror each other. */
    for (int j = 0; j < HYQ_NUM_JOINTS; ++j) s->q[j] += 0.01f * (float)((j * 7) % 5 - 2);
    for (int k = 0; k < 3; ++k) { s->trunk_rpy[k] = rpy[k]; s->trunk_omega[k] = om[k]; }
    s->trunk_z = trunk_standing_height() + dz;
    s->trunk_zd = zd;
}

/* Runs both over a stance sequence (one pattern per tick, as bit masks). */
static void run(const trunk_params_t *p, const hyq_sensors_t *s, const uint8_t *masks, int n)
{
    trunk_ctrl_t t;
    trunk_ctrl_init(&t, p, DT);
    ref_t r;
    memset(&r, 0, sizeof r);
    for (int k = 0; k < n; ++k) {
        uint8_t st[HYQ_NUM_LEGS];
        for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) st[leg] = (uint8_t)((masks[k] >> leg) & 1u);
        float tau[HYQ_NUM_JOINTS];
        for (int j = 0; j < HYQ_NUM_JOINTS; ++j) tau[j] = 123.0f;   /* overwritten every tick */
        trunk_ctrl_step(&t, s, st, tau);
        ref_step(&r, p, (double)DT, s, st);
        check_same(&t, &r, tau);
    }
}

/* Touchdowns and lift-offs at different ticks: weights part-way, 1..4 legs. */
static const uint8_t k_seq[] = { 0x9, 0x9, 0x9, 0xf, 0xf, 0xd, 0xd, 0x5, 0x7, 0x7, 0xf, 0xf,
                                 0xf, 0xf, 0xf, 0xf, 0xf, 0x6, 0x6, 0x6, 0x6, 0x6, 0xe, 0xe,
                                 0xb, 0xb, 0x9, 0x9, 0x9, 0x9, 0x9, 0x9, 0x9, 0x9, 0x9, 0x9 };
#define N_SEQ ((int)(sizeof k_seq / sizeof k_seq[0]))

static void generic_params(trunk_params_t *p)
{
    trunk_params_default(p);
    p->com_offset[0] = 0.031f;
    p->com_offset[1] = -0.017f;
    p->com_offset[2] = 0.012f;
    p->rpy_des[0] = 0.02f;
    p->rpy_des[1] = -0.015f;
    p->rpy_des[2] = 0.4f;
    p->ki_rpy[0] = 20000.0f;    /* large: the integral matters within the run */
    p->ki_rpy[1] = 30000.0f;
    p->ki_rpy[2] = 10000.0f;
    p->kd_rpy[2] = 60.0f;
}

static void test_matches_reference_over_stance_changes(void **state)
{
    (void)state;
    trunk_params_t p;
    generic_params(&p);
    hyq_sensors_t s;
    const float rpy[3] = { 0.05f, -0.04f, 0.9f }, om[3] = { 0.3f, -0.2f, 0.5f };
    sensors(&s, rpy, om, -0.012f, 0.07f);
    run(&p, &s, k_seq, N_SEQ);
    /* A yaw error past pi wraps the other way (yaw 3.0, wanted -2.9). */
    p.rpy_des[2] = -2.9f;
    s.trunk_rpy[2] = 3.0f;
    run(&p, &s, k_seq, N_SEQ);
    p.rpy_des[2] = 2.9f;
    s.trunk_rpy[2] = -3.0f;
    run(&p, &s, k_seq, N_SEQ);
    /* Far out: reduced first (|e| > 3 pi). */
    p.rpy_des[2] = 0.0f;
    s.trunk_rpy[2] = 40.0f;
    run(&p, &s, k_seq, 6);
    s.trunk_rpy[2] = -40.0f;
    run(&p, &s, k_seq, 6);
}

/* The yaw error exactly at -pi, pi, 3 pi (the edges of the wrap) and just past. */
static void test_yaw_wrap_edges(void **state)
{
    (void)state;
    const float es[] = { PI_F, -PI_F, nextafterf(PI_F, 9.0f), nextafterf(-PI_F, -9.0f),
                         3.0f * PI_F, -3.0f * PI_F, nextafterf(3.0f * PI_F, 99.0f),
                         nextafterf(-3.0f * PI_F, -99.0f), nextafterf(3.0f * PI_F, 0.0f) };
    for (size_t n = 0; n < sizeof es / sizeof es[0]; ++n) {
        trunk_params_t p;
        trunk_params_default(&p);
        p.rpy_des[2] = es[n];     /* trunk yaw 0: e = es[n] exactly */
        hyq_sensors_t s;
        const float z3[3] = { 0, 0, 0 };
        sensors(&s, z3, z3, 0.0f, 0.0f);
        trunk_ctrl_t t;
        trunk_ctrl_init(&t, &p, DT);
        float tau[HYQ_NUM_JOINTS];
        const uint8_t all[HYQ_NUM_LEGS] = { 1, 1, 1, 1 };
        trunk_ctrl_step(&t, &s, all, tau);
        assert_float_equal(t.w_des[5], p.kp_rpy[2] * wrap(es[n]), 1e-3f);
        assert_true(fabsf(wrap(es[n])) <= PI_F);
    }
    /* The wrapped values themselves: pi stays pi, -pi stays -pi. */
    assert_float_equal(wrap(PI_F), PI_F, 0.0f);
    assert_float_equal(wrap(-PI_F), -PI_F, 0.0f);
}

static void test_clamps_match_reference(void **state)
{
    (void)state;
    trunk_params_t p;
    generic_params(&p);
    hyq_sensors_t s;
    const float rpy[3] = { 0.25f, -0.3f, 0.1f }, om[3] = { 1.0f, -1.5f, 0.2f };
    sensors(&s, rpy, om, -0.05f, -0.3f);
    /* fz_max below the load, a narrow cone, a low integral clamp (both signs). */
    p.fz_max = 260.0f;
    p.mu = 0.05f;
    p.int_max = 3.0f;
    p.lambda = 0.1f;              /* the two-foot cases well conditioned in float32 */
    run(&p, &s, k_seq, N_SEQ);
    s.trunk_rpy[0] = -0.25f;
    s.trunk_rpy[1] = 0.3f;
    run(&p, &s, k_seq, N_SEQ);
    /* Too high: some feet would pull (f_z < 0 -> 0). */
    sensors(&s, rpy, om, 0.06f, 0.0f);
    run(&p, &s, k_seq, N_SEQ);
    /* No ramp: weights step to 0 / 1. */
    generic_params(&p);
    p.lambda = 0.1f;
    p.ramp_s = 0.0f;
    run(&p, &s, k_seq, N_SEQ);
    p.ramp_s = -1.0f;
    run(&p, &s, k_seq, 8);
    p.ramp_s = -0.5f;
    run(&p, &s, k_seq, 8);
    /* Far too high: every foot would pull; a small yaw integral gain. */
    generic_params(&p);
    p.ki_rpy[2] = 0.5f;
    sensors(&s, rpy, om, 0.5f, 0.0f);
    run(&p, &s, k_seq, N_SEQ);
}

/* w_des[0..1] are 0 after every step whatever they held; a failed solve with
 * no leg down is no failure (nothing was solved). */
static void test_wrench_xy_zero_and_no_leg_failure(void **state)
{
    (void)state;
    trunk_params_t p;
    trunk_params_default(&p);
    trunk_ctrl_t t;
    trunk_ctrl_init(&t, &p, DT);
    hyq_sensors_t s;
    const float z3[3] = { 0, 0, 0 };
    sensors(&s, z3, z3, 0.0f, 0.0f);
    float tau[HYQ_NUM_JOINTS];
    const uint8_t all[HYQ_NUM_LEGS] = { 1, 1, 1, 1 }, none[HYQ_NUM_LEGS] = { 0, 0, 0, 0 };
    t.w_des[0] = 7.0f;
    t.w_des[1] = -7.0f;
    trunk_ctrl_step(&t, &s, all, tau);
    assert_float_equal(t.w_des[0], 0.0f, 0.0f);
    assert_float_equal(t.w_des[1], 0.0f, 0.0f);
    trunk_ctrl_init(&t, &p, DT);
    t.p.lambda = NAN;
    trunk_ctrl_step(&t, &s, none, tau);
    assert_int_equal(t.solve_failed, 0);
}

/* Weight exactly 1 after ramp_s / dt ticks, exactly 0 again; no legs: no solve. */
static void test_weight_edges_and_no_legs(void **state)
{
    (void)state;
    trunk_params_t p;
    trunk_params_default(&p);
    p.ramp_s = 4.0f * DT;         /* step 1/4: exact in float */
    trunk_ctrl_t t;
    trunk_ctrl_init(&t, &p, DT);
    hyq_sensors_t s;
    const float z3[3] = { 0, 0, 0 };
    sensors(&s, z3, z3, 0.0f, 0.0f);
    float tau[HYQ_NUM_JOINTS];
    const uint8_t one[HYQ_NUM_LEGS] = { 0, 1, 0, 0 }, none[HYQ_NUM_LEGS] = { 0, 0, 0, 0 };
    const float w_up[] = { 0.25f, 0.5f, 0.75f, 1.0f, 1.0f };
    for (int k = 0; k < 5; ++k) {
        trunk_ctrl_step(&t, &s, one, tau);
        assert_float_equal(t.weight[HYQ_RF], w_up[k], 1e-6f);
        assert_float_equal(t.weight[HYQ_LF], 0.0f, 0.0f);
        assert_true(t.f_foot[HYQ_RF][2] > 0.0f);
    }
    for (int k = 0; k < 5; ++k) {
        trunk_ctrl_step(&t, &s, none, tau);
        assert_float_equal(t.weight[HYQ_RF], k < 3 ? w_up[2 - k] : 0.0f, 1e-6f);
    }
    assert_int_equal(t.solve_failed, 0);
    for (int j = 0; j < HYQ_NUM_JOINTS; ++j) assert_float_equal(tau[j], 0.0f, 0.0f);
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg)
        for (int k = 0; k < 3; ++k) assert_float_equal(t.f_foot[leg][k], 0.0f, 0.0f);
    /* The wrench is still computed with no leg down. */
    assert_float_equal(t.w_des[2], p.mass * p.g, 1e-2f);
}

/* A non-SPD system (lambda NaN): solve_failed, all forces and torques 0. */
static void test_failed_solve_zeroes_everything(void **state)
{
    (void)state;
    trunk_params_t p;
    trunk_params_default(&p);
    trunk_ctrl_t t;
    trunk_ctrl_init(&t, &p, DT);
    hyq_sensors_t s;
    const float z3[3] = { 0, 0, 0 };
    sensors(&s, z3, z3, 0.0f, 0.0f);
    float tau[HYQ_NUM_JOINTS];
    const uint8_t all[HYQ_NUM_LEGS] = { 1, 1, 1, 1 };
    for (int k = 0; k < 20; ++k) trunk_ctrl_step(&t, &s, all, tau);
    assert_true(t.f_foot[HYQ_LF][2] > 100.0f);
    t.p.lambda = NAN;
    for (int j = 0; j < HYQ_NUM_JOINTS; ++j) tau[j] = 5.0f;
    trunk_ctrl_step(&t, &s, all, tau);
    assert_int_equal(t.solve_failed, 1);
    for (int j = 0; j < HYQ_NUM_JOINTS; ++j) assert_float_equal(tau[j], 0.0f, 0.0f);
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg)
        for (int k = 0; k < 3; ++k) assert_float_equal(t.f_foot[leg][k], 0.0f, 0.0f);
    t.p.lambda = 0.01f;
    trunk_ctrl_step(&t, &s, all, tau);
    assert_int_equal(t.solve_failed, 0);
}

/* init: weights, forces, wrench, integral and the failure flag all start at 0. */
static void test_init_clears_state(void **state)
{
    (void)state;
    trunk_params_t p;
    trunk_params_default(&p);
    trunk_ctrl_t t;
    memset(&t, 0x7f, sizeof t);
    trunk_ctrl_init(&t, &p, DT);
    assert_float_equal(t.dt, DT, 0.0f);
    assert_int_equal(t.solve_failed, 0);
    for (int leg = 0; leg < HYQ_NUM_LEGS; ++leg) {
        assert_float_equal(t.weight[leg], 0.0f, 0.0f);
        for (int k = 0; k < 3; ++k) assert_float_equal(t.f_foot[leg][k], 0.0f, 0.0f);
    }
    for (int k = 0; k < 6; ++k) assert_float_equal(t.w_des[k], 0.0f, 0.0f);
    for (int k = 0; k < 3; ++k) assert_float_equal(t.rpy_int[k], 0.0f, 0.0f);
    assert_memory_equal(&t.p, &p, sizeof p);
    /* Defaults that are not tuning numbers: no offset, level, yaw integral off. */
    for (int k = 0; k < 3; ++k) {
        assert_float_equal(p.com_offset[k], 0.0f, 0.0f);
        assert_float_equal(p.rpy_des[k], 0.0f, 0.0f);
    }
    assert_float_equal(p.ki_rpy[2], 0.0f, 0.0f);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_matches_reference_over_stance_changes),
        cmocka_unit_test(test_yaw_wrap_edges),
        cmocka_unit_test(test_clamps_match_reference),
        cmocka_unit_test(test_weight_edges_and_no_legs),
        cmocka_unit_test(test_failed_solve_zeroes_everything),
        cmocka_unit_test(test_init_clears_state),
        cmocka_unit_test(test_wrench_xy_zero_and_no_leg_failure),
    };
    return cmocka_run_group_tests_name("trunk_reference", tests, NULL, NULL);
}
