/*
 * rls.h - FORCE / recursive least squares for a linear readout, float32,
 * in Bierman's U-D factorised form.
 *
 * Math (one tick, h = hidden state, y = target, lambda = 1):
 *     k = P h / (1 + h^T P h)
 *     P <- P - k h^T P                       P0 = I / alpha
 *     e = W^T h - y                          (a-priori error, old W)
 *     W <- W - k e^T
 * P is never stored: P = U D U^T with U unit upper triangular and D diagonal.
 * Bierman's update rewrites U and D so that the new product is the RLS P; D
 * stays > 0 by construction (each d_j is multiplied by a ratio of two positive
 * numbers), so P is symmetric positive definite whatever the round-off --
 * which plain float32 RLS does not guarantee over 1e6 updates (docs/network.md).
 * Cost per update: ~1.5 n^2 + 2 n*outputs multiply-adds, one pass over U.
 */
#ifndef HYQ_RLS_H
#define HYQ_RLS_H

#ifndef RLS_MAX_N
#ifdef ELM_MAX_HIDDEN
#define RLS_MAX_N ELM_MAX_HIDDEN
#else
#define RLS_MAX_N 80
#endif
#endif
#define RLS_MAX_OUT 16
/* Strict upper triangle, packed by columns: U(i,j), i < j, at u[j(j-1)/2 + i]. */
#define RLS_U_SIZE (RLS_MAX_N * (RLS_MAX_N - 1) / 2)

typedef struct {
    int   n, outputs;
    float u[RLS_U_SIZE > 0 ? RLS_U_SIZE : 1];
    float d[RLS_MAX_N];
    /* W(i,o) at w[i * RLS_MAX_OUT + o]; columns o >= outputs stay 0, so the
     * readout loops always run over RLS_MAX_OUT (a constant the compiler vectorises). */
    float w[RLS_MAX_N * RLS_MAX_OUT];
    float gain[RLS_MAX_N];              /* last gain k (scratch, kept for tests) */
    float err[RLS_MAX_OUT];             /* last a-priori error e */
    unsigned long updates;
} rls_t;

/* U = I, D = 1/alpha, W = 0.  0, or -EINVAL (n, outputs out of range, alpha not > 0). */
int  rls_init(rls_t *r, int n, int outputs, float alpha);
/* y = W^T h (outputs values). */
void rls_predict(const rls_t *r, const float *h, float *y);
/* One FORCE/RLS step toward target y (outputs values).  Returns 1 + h^T P h
 * (the innovation scale, >= 1), or -1 without touching the state when h or y
 * holds a non-finite value. */
float rls_update(rls_t *r, const float *h, const float *y);
/* P = U D U^T as a dense n x n row-major matrix (tests / diagnostics, O(n^3)). */
void rls_get_p(const rls_t *r, float *p);

#endif
