/*
 * rls.c - Bierman U-D RLS update, see rls.h.
 *
 * Bierman's loop is split in three passes (f = U^T h; the scalar recursion
 * for a, d and lambda; the column sweep), which is the same arithmetic as
 * the textbook single loop (column j is only read for f_j before iteration
 * j rewrites it) but keeps the long serial dependency (dot -> divide ->
 * update) out of the vector loops.  Columns of the packed triangle are
 * contiguous in memory.
 * Inner loops are written in chunks of RLS_LANES with a fixed trip count so
 * that -O2 vectorises them (gcc's default cost model at -O2 only vectorises
 * loops that need no scalar remainder); the remainder is a short scalar loop.
 */
#include "rls.h"

#include <errno.h>
#include <math.h>

#include "linalg_small.h"

#define RLS_LANES 8

int rls_init(rls_t *r, int n, int outputs, float alpha)
{
    if (n < 1 || n > RLS_MAX_N || outputs < 1 || outputs > RLS_MAX_OUT ||
        !(alpha > 0.0f) || !isfinite(alpha))
        return -EINVAL;
    r->n = n;
    r->outputs = outputs;
    r->updates = 0;
    for (int i = 0; i < (int)(sizeof r->u / sizeof r->u[0]); i++)
        r->u[i] = 0.0f;
    for (int i = 0; i < RLS_MAX_N; i++) {
        r->d[i] = 1.0f / alpha;
        r->gain[i] = 0.0f;
    }
    for (int i = 0; i < RLS_MAX_N * RLS_MAX_OUT; i++)
        r->w[i] = 0.0f;
    for (int o = 0; o < RLS_MAX_OUT; o++)
        r->err[o] = 0.0f;
    return 0;
}

/* All RLS_MAX_OUT outputs (the padding ones are 0). */
static void predict_all(const rls_t *r, const float *h, float acc[RLS_MAX_OUT])
{
    for (int o = 0; o < RLS_MAX_OUT; o++)
        acc[o] = 0.0f;
    for (int i = 0; i < r->n; i++) {
        const float *wi = &r->w[i * RLS_MAX_OUT];
        const float hi = h[i];
        for (int o = 0; o < RLS_MAX_OUT; o++)
            acc[o] += wi[o] * hi;
    }
}

void rls_predict(const rls_t *r, const float *h, float *y)
{
    float acc[RLS_MAX_OUT];
    predict_all(r, h, acc);
    for (int o = 0; o < r->outputs; o++)
        y[o] = acc[o];
}

/* sum a[i] b[i] with RLS_LANES independent partial sums: breaks the serial
 * add chain (latency-bound otherwise) and vectorises; summation order is
 * fixed, so results are deterministic. */
static float dot(const float *restrict a, const float *restrict b, int n)
{
    float part[RLS_LANES] = {0.0f};
    int i = 0;
    for (; i + RLS_LANES <= n; i += RLS_LANES)
        for (int l = 0; l < RLS_LANES; l++)
            part[l] += a[i + l] * b[i + l];
    float s = 0.0f;
    for (; i < n; i++)
        s += a[i] * b[i];
    for (int l = 0; l < RLS_LANES; l++)
        s += part[l];
    return s;
}

/* The Bierman column step: u <- u + lam b, b <- b + v u_old (same i). */
static void column_update(float *restrict u, float *restrict b, float lam, float v, int n)
{
    int i = 0;
    for (; i + RLS_LANES <= n; i += RLS_LANES)
        for (int l = 0; l < RLS_LANES; l++) {
            const float uo = u[i + l];
            u[i + l] = uo + lam * b[i + l];
            b[i + l] += v * uo;
        }
    for (; i < n; i++) {
        const float uo = u[i];
        u[i] = uo + lam * b[i];
        b[i] += v * uo;
    }
}

float rls_update(rls_t *r, const float *h, const float *y)
{
    const int n = r->n;
    if (!vec_all_finite(h, n) || !vec_all_finite(y, r->outputs))
        return -1.0f;

    /* Pass 1: f = U^T h (old U).  Columns are independent, so their dot
     * products overlap in the pipeline instead of serialising with pass 3. */
    float f[RLS_MAX_N], lam[RLS_MAX_N], v[RLS_MAX_N];
    const float *colr = r->u;            /* column j: j entries */
    for (int j = 0; j < n; j++) {
        f[j] = h[j] + dot(colr, h, j);
        colr += j;
    }
    /* Pass 2: the scalar recursion a_j = a_{j-1} + d_j f_j^2 (a_{-1} = 1),
     * d_j <- d_j a_{j-1} / a_j, lambda_j = -f_j / a_{j-1}.  One division per
     * unit; each 1/a is reused as the next unit's 1/a_{j-1}. */
    float a = 1.0f, inv_a_old = 1.0f;
    for (int j = 0; j < n; j++) {
        v[j] = r->d[j] * f[j];
        const float a_new = a + f[j] * v[j];
        const float inv_a = 1.0f / a_new;
        r->d[j] *= a * inv_a;
        lam[j] = -f[j] * inv_a_old;
        a = a_new;
        inv_a_old = inv_a;
    }
    /* Pass 3: U(:,j) <- U(:,j) + lambda_j b, b <- b + v_j U_old(:,j), b_j = v_j. */
    float *b = r->gain;                  /* unnormalised gain, becomes k = b / a */
    float *col = r->u;
    for (int j = 0; j < n; j++) {
        column_update(col, b, lam[j], v[j], j);
        b[j] = v[j];
        col += j;
    }

    /* A-priori error with the old W, then W <- W - k e^T. */
    float e[RLS_MAX_OUT];
    predict_all(r, h, e);
    for (int o = 0; o < r->outputs; o++)
        e[o] -= y[o];
    for (int o = 0; o < RLS_MAX_OUT; o++)
        r->err[o] = e[o];
    for (int i = 0; i < n; i++) {
        b[i] *= inv_a_old;                /* 1 / (1 + h^T P h) */
        float *wi = &r->w[i * RLS_MAX_OUT];
        const float ki = b[i];
        for (int o = 0; o < RLS_MAX_OUT; o++)
            wi[o] -= ki * e[o];
    }
    r->updates++;
    return a;
}

void rls_get_p(const rls_t *r, float *p)
{
    const int n = r->n;
    /* P(i,k) = sum_j U(i,j) d_j U(k,j), U(i,j) = 0 for i > j, 1 on the diagonal. */
    for (int i = 0; i < n; i++)
        for (int k = 0; k < n; k++) {
            double s = 0.0;
            int j0 = i > k ? i : k;
            for (int j = j0; j < n; j++) {
                const float *cj = &r->u[j * (j - 1) / 2];
                float uij = (i == j) ? 1.0f : cj[i];
                float ukj = (k == j) ? 1.0f : cj[k];
                s += (double)uij * (double)r->d[j] * (double)ukj;
            }
            p[i * n + k] = (float)s;
        }
}
