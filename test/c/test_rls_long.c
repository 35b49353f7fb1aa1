/* test_rls_long.c - float32 health of the U-D RLS over 1e6 updates at the
 * paper size (N = 80, 16 outputs), on hidden states of the ELM driven by a
 * synthetic trot (strongly correlated regressors: the hard case for RLS),
 * tracked against a textbook float64 RLS on a dense P run alongside. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>

#include "elm.h"
#include "elm_test_synth.h"

#define N       80
#define NOUT    16
#define POOL    2000
#define UPDATES 1000000L
#define CHECK   100000L

static elm_t e;
static rls_t r;
static float hpool[POOL][N], ypool[POOL][NOUT];
static double P[N * N], W[N * NOUT];

/* Textbook RLS in double: P <- P - P h h^T P / (1 + h^T P h), W <- W - P_new h e^T. */
static void ref_update(const float *hf, const float *yf)
{
    double h[N], ph[N], e[NOUT];
    for (int i = 0; i < N; i++) h[i] = hf[i];
    double den = 1.0;
    for (int i = 0; i < N; i++) {
        double s = 0.0;
        for (int j = 0; j < N; j++) s += P[i * N + j] * h[j];
        ph[i] = s;
        den += h[i] * s;
    }
    for (int o = 0; o < NOUT; o++) {
        double s = -(double)yf[o];
        for (int i = 0; i < N; i++) s += W[i * NOUT + o] * h[i];
        e[o] = s;
    }
    for (int i = 0; i < N; i++) {
        const double ki = ph[i] / den;
        for (int j = 0; j < N; j++) P[i * N + j] -= ki * ph[j];
        for (int o = 0; o < NOUT; o++) W[i * NOUT + o] -= ki * e[o];
    }
}

static int cholesky_ok(const float *pf)
{
    static double a[N * N];
    for (int i = 0; i < N * N; i++) a[i] = pf[i];
    for (int j = 0; j < N; j++) {
        double s = a[j * N + j];
        for (int k = 0; k < j; k++) s -= a[j * N + k] * a[j * N + k];
        if (!(s > 0.0)) return 0;
        a[j * N + j] = sqrt(s);
        for (int i = j + 1; i < N; i++) {
            double t = a[i * N + j];
            for (int k = 0; k < j; k++) t -= a[i * N + k] * a[j * N + k];
            a[i * N + j] = t / a[j * N + j];
        }
    }
    return 1;
}

static void test_million_updates_track_float64(void **state)
{
    (void)state;
    elm_config_t c;
    elm_config_default(&c);
    assert_int_equal(elm_init(&e, &c), 0);
    uint32_t ns = 3;
    float g[4], y[16], yh[16];
    for (long k = 0; k < 500 + POOL; k++) {       /* fill the buffer, then collect */
        synth_trot(k, 5.0, &ns, g, y);
        elm_step(&e, g, y, 1, yh);                 /* training fits the input scaler */
        if (k >= 500)
            for (int i = 0; i < N; i++) hpool[k - 500][i] = e.h[i];
        if (k >= 500)
            for (int o = 0; o < NOUT; o++) ypool[k - 500][o] = y[o];
    }
    assert_int_equal(rls_init(&r, N, NOUT, 1.0f), 0);
    for (int i = 0; i < N * N; i++) P[i] = (i % (N + 1) == 0) ? 1.0 : 0.0;
    for (int i = 0; i < N * NOUT; i++) W[i] = 0.0;

    double yrange = 0.0;
    for (int o = 0; o < NOUT; o++) {
        float lo = ypool[0][o], hi = lo;
        for (int k = 1; k < POOL; k++) { lo = fminf(lo, ypool[k][o]); hi = fmaxf(hi, ypool[k][o]); }
        if (hi - lo > yrange) yrange = hi - lo;
    }
    static float pf[N * N];
    for (long u = 1; u <= UPDATES; u++) {
        const int p = (int)(u % POOL);
        assert_true(rls_update(&r, hpool[p], ypool[p]) >= 1.0f);
        ref_update(hpool[p], ypool[p]);
        if (u % CHECK)
            continue;
        /* Health: D > 0, everything finite, P = U D U^T positive definite. */
        for (int i = 0; i < N; i++)
            assert_true(r.d[i] > 0.0f && isfinite(r.d[i]));
        for (int i = 0; i < N * NOUT; i++)
            assert_true(isfinite(r.w[(i / NOUT) * RLS_MAX_OUT + i % NOUT]));
        rls_get_p(&r, pf);
        assert_true(cholesky_ok(pf));
        /* Tracking: predictions on the whole pool, float32 vs float64. */
        double maxdiff = 0.0, perr = 0.0, pnorm = 0.0;
        for (int k = 0; k < POOL; k++) {
            float yf[NOUT];
            rls_predict(&r, hpool[k], yf);
            for (int o = 0; o < NOUT; o++) {
                double yd = 0.0;
                for (int i = 0; i < N; i++) yd += W[i * NOUT + o] * hpool[k][i];
                assert_true(isfinite(yf[o]));
                maxdiff = fmax(maxdiff, fabs((double)yf[o] - yd));
            }
        }
        for (int i = 0; i < N * N; i++) {
            perr += ((double)pf[i] - P[i]) * ((double)pf[i] - P[i]);
            pnorm += P[i] * P[i];
        }
        printf("# %7ld updates: max |yhat32 - yhat64| / range = %.2e, |P32 - P64|_F / |P64|_F = %.2e\n",
               u, maxdiff / yrange, sqrt(perr / pnorm));
        assert_true(maxdiff / yrange < 1e-3);
        assert_true(sqrt(perr / pnorm) < 1e-2);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_million_updates_track_float64),
    };
    return cmocka_run_group_tests_name("rls_long", tests, NULL, NULL);
}
