/*
 * elm_forward.c - the hidden layer's inner products, portable C, and the
 * choice of kernel (elm_forward.h; the x86-64 kernels: elm_forward_x86.c).
 */
#include "elm_forward.h"

#include "elm.h"

/* Units per pass of the portable kernel: 4 units x 4 inputs keep their 64-bit
 * sums and the tap's 4 inputs in registers (Cortex-M4: SMLAL, 1 cycle each). */
#define PORTABLE_UNITS 4

static void forward_int8_portable(const int8_t *w, const float *window, int taps, int npad,
                                  float step, float *z)
{
    int32_t x[ELM_MAX_FAN_IN];
    for (int k = 0; k < 4 * taps; k++)
        x[k] = elm_x_fixed(window[k]);
    const float scale = elm_z_scale(step);
    for (int n0 = 0; n0 < npad; n0 += PORTABLE_UNITS) {
        int64_t acc[PORTABLE_UNITS] = {0};
        for (int t = 0; t < taps; t++) {
            const int32_t *xt = &x[4 * t];
            const int8_t *q = &w[((long)t * npad + n0) * 4];
            for (int u = 0; u < PORTABLE_UNITS; u++)
                acc[u] += (int64_t)q[4 * u] * xt[0] + (int64_t)q[4 * u + 1] * xt[1] +
                          (int64_t)q[4 * u + 2] * xt[2] + (int64_t)q[4 * u + 3] * xt[3];
        }
        for (int u = 0; u < PORTABLE_UNITS; u++)
            z[n0 + u] = (float)acc[u] * scale;
    }
}
_Static_assert(ELM_BLOCK % PORTABLE_UNITS == 0, "npad must be a multiple of PORTABLE_UNITS");

void elm_forward_int8(hyq_kernel_t k, const int8_t *w, const int32_t *qsum, const float *window,
                      int taps, int npad, float step, float *z)
{
#ifdef HYQ_HAVE_X86_KERNELS
    if (k == HYQ_KERNEL_AVX512) {
        elm_forward_int8_avx512(w, qsum, window, taps, npad, step, z);
        return;
    }
    if (k == HYQ_KERNEL_AVX2) {
        elm_forward_int8_avx2(w, window, taps, npad, step, z);
        return;
    }
#else
    (void)k;
    (void)qsum;
#endif
    forward_int8_portable(w, window, taps, npad, step, z);
}

/* Blocks of 16 units computed together: each has its own stream of weights
 * and its own 16 sums; several blocks at once give the x86 core independent
 * add chains (the sums are latency-bound otherwise).  The Cortex-M4F has 32
 * single-precision registers: one block. */
#if defined(__x86_64__)
#define FLOAT_BLOCKS 5
#else
#define FLOAT_BLOCKS 1
#endif

static inline void float_blocks(const float *w, const float *window, int fan_in, int nb, float *z)
{
    float acc[FLOAT_BLOCKS][ELM_BLOCK] = {{0.0f}};
    for (int k = 0; k < fan_in; k++) {
        const float xk = window[k];
        for (int b = 0; b < nb; b++) {
            const float *wk = &w[((long)b * fan_in + k) * ELM_BLOCK];
            for (int j = 0; j < ELM_BLOCK; j++)
                acc[b][j] += wk[j] * xk;
        }
    }
    for (int b = 0; b < nb; b++)
        for (int j = 0; j < ELM_BLOCK; j++)
            z[b * ELM_BLOCK + j] = acc[b][j];
}

HYQ_SIMD_CLONES
void elm_forward_float(const float *w, const float *window, int taps, int npad, float *z)
{
    const int fan_in = 4 * taps, blocks = npad / ELM_BLOCK;
    for (int b0 = 0; b0 < blocks; b0 += FLOAT_BLOCKS) {
        const float *wb = &w[(long)b0 * fan_in * ELM_BLOCK];
        float *zb = &z[b0 * ELM_BLOCK];
        /* a constant block count per call, so the sums stay in registers */
        switch (blocks - b0 < FLOAT_BLOCKS ? blocks - b0 : FLOAT_BLOCKS) {
#if FLOAT_BLOCKS == 5
        case 5: float_blocks(wb, window, fan_in, 5, zb); break;
        case 4: float_blocks(wb, window, fan_in, 4, zb); break;
        case 3: float_blocks(wb, window, fan_in, 3, zb); break;
        case 2: float_blocks(wb, window, fan_in, 2, zb); break;
#endif
        default: float_blocks(wb, window, fan_in, 1, zb); break;
        }
    }
}
