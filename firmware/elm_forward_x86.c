/*
 * elm_forward_x86.c - the int8 hidden-layer kernels for x86-64 hosts
 * (elm_forward.h).  Both compute exactly the integer sums of the portable
 * kernel, so all three give the same bits; the test is
 * test/c/test_elm_kernels.c.  Compiled to nothing elsewhere.
 *
 * AVX-512 (F, BW, DQ, VNNI): X + 2^31 is split into four unsigned bytes
 * (limbs); VPDPBUSD multiplies 4 limb bytes by 4 int8 weights and adds the 4
 * products into a 32-bit lane: one instruction = one tap, 16 units, 4 inputs,
 * one limb.  sum_k q X = sum_b 2^(8b) S_b - 2^31 sum_k q.  No lane overflows:
 * |S_b| <= 4 * 255 * 127 * taps < 2^31 for taps < 16,000.
 * AVX2: X = hi * 2^15 + lo (hi signed, lo in [0, 2^15)), both int16; the
 * weights are widened to int16 and VPMADDWD adds pairs of products into
 * 32-bit lanes: |lane| <= 2 * 127 * 2^15 * taps < 2^31 for taps <= 256.
 */
#include "elm_forward.h"

#ifdef HYQ_HAVE_X86_KERNELS

#include <immintrin.h>

#include "elm.h"

_Static_assert(ELM_MAX_TAPS <= 256, "AVX2 kernel: 32-bit lanes overflow beyond 256 taps");

#define AVX512_TARGET __attribute__((target("avx512f,avx512bw,avx512dq,avx512vnni")))
#define AVX2_TARGET __attribute__((target("avx2")))

/* ---------------------------------------------------------------- AVX-512 */

/* The window as limbs: for tap t, limbs[4 t + b] holds byte b of X + 2^31 of
 * the tap's 4 inputs (one byte per input, input 0 lowest). */
AVX512_TARGET static void avx512_limbs(const float *window, int n, uint32_t *limbs)
{
    const __m512 lim = _mm512_set1_ps(ELM_X_LIMIT), one = _mm512_set1_ps((float)(1L << ELM_X_FRAC_BITS));
    const __m512i bias = _mm512_set1_epi32((int)0x80000000u);
    /* per 16-byte lane (one tap): bytes b of the 4 inputs together */
    const __m512i gather = _mm512_broadcast_i32x4(
        _mm_setr_epi8(0, 4, 8, 12, 1, 5, 9, 13, 2, 6, 10, 14, 3, 7, 11, 15));
    for (int i = 0; i < n; i += 16) {
        const __mmask16 m = n - i >= 16 ? (__mmask16)0xffff : (__mmask16)((1u << (n - i)) - 1u);
        __m512 x = _mm512_maskz_loadu_ps(m, &window[i]);
        x = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(x, x, _CMP_ORD_Q), x);     /* NaN -> 0 */
        x = _mm512_max_ps(_mm512_min_ps(x, lim), _mm512_sub_ps(_mm512_setzero_ps(), lim));
        const __m512i X = _mm512_cvttps_epi32(_mm512_mul_ps(x, one));
        const __m512i l = _mm512_shuffle_epi8(_mm512_xor_si512(X, bias), gather);
        _mm512_mask_storeu_epi32(&limbs[i], m, l);
    }
}

/* C blocks of 16 units (C a constant after inlining): 4 C accumulators. */
AVX512_TARGET static inline __attribute__((always_inline)) void
avx512_blocks(const int C, const int8_t *w, const uint32_t *limbs, const int32_t *qsum, int taps,
              int npad, __m512 scale, float *z)
{
    __m512i s[4][5];
    for (int b = 0; b < 4; b++)
        for (int c = 0; c < C; c++)
            s[b][c] = _mm512_setzero_si512();
    for (int t = 0; t < taps; t++) {
        const int8_t *wt = &w[(long)t * npad * 4];
        const __m512i l0 = _mm512_set1_epi32((int)limbs[4 * t]), l1 = _mm512_set1_epi32((int)limbs[4 * t + 1]),
                      l2 = _mm512_set1_epi32((int)limbs[4 * t + 2]), l3 = _mm512_set1_epi32((int)limbs[4 * t + 3]);
        for (int c = 0; c < C; c++) {
            const __m512i q = _mm512_loadu_si512((const void *)&wt[64 * c]);
            s[0][c] = _mm512_dpbusd_epi32(s[0][c], l0, q);
            s[1][c] = _mm512_dpbusd_epi32(s[1][c], l1, q);
            s[2][c] = _mm512_dpbusd_epi32(s[2][c], l2, q);
            s[3][c] = _mm512_dpbusd_epi32(s[3][c], l3, q);
        }
    }
    for (int c = 0; c < C; c++) {
        const __m512i qs = _mm512_loadu_si512((const void *)&qsum[16 * c]);
        for (int half = 0; half < 2; half++) {
#define WIDEN(v) _mm512_cvtepi32_epi64(half ? _mm512_extracti64x4_epi64((v), 1) : _mm512_castsi512_si256(v))
            __m512i acc = WIDEN(s[0][c]);
            acc = _mm512_add_epi64(acc, _mm512_slli_epi64(WIDEN(s[1][c]), 8));
            acc = _mm512_add_epi64(acc, _mm512_slli_epi64(WIDEN(s[2][c]), 16));
            acc = _mm512_add_epi64(acc, _mm512_slli_epi64(WIDEN(s[3][c]), 24));
            acc = _mm512_sub_epi64(acc, _mm512_slli_epi64(WIDEN(qs), 31));
#undef WIDEN
            const __m256 f = _mm512_cvtepi64_ps(acc);
            _mm256_storeu_ps(&z[16 * c + 8 * half], _mm256_mul_ps(f, _mm512_castps512_ps256(scale)));
        }
    }
}

AVX512_TARGET void elm_forward_int8_avx512(const int8_t *w, const int32_t *qsum, const float *window,
                                           int taps, int npad, float step, float *z)
{
    uint32_t limbs[ELM_MAX_FAN_IN];
    avx512_limbs(window, 4 * taps, limbs);
    const __m512 scale = _mm512_set1_ps(elm_z_scale(step));
    const int blocks = npad / ELM_BLOCK;
    for (int b0 = 0; b0 < blocks; b0 += 5) {
        const int8_t *wb = &w[b0 * ELM_BLOCK * 4];
        switch (blocks - b0 < 5 ? blocks - b0 : 5) {
        case 5: avx512_blocks(5, wb, limbs, &qsum[b0 * ELM_BLOCK], taps, npad, scale, &z[b0 * ELM_BLOCK]); break;
        case 4: avx512_blocks(4, wb, limbs, &qsum[b0 * ELM_BLOCK], taps, npad, scale, &z[b0 * ELM_BLOCK]); break;
        case 3: avx512_blocks(3, wb, limbs, &qsum[b0 * ELM_BLOCK], taps, npad, scale, &z[b0 * ELM_BLOCK]); break;
        case 2: avx512_blocks(2, wb, limbs, &qsum[b0 * ELM_BLOCK], taps, npad, scale, &z[b0 * ELM_BLOCK]); break;
        default: avx512_blocks(1, wb, limbs, &qsum[b0 * ELM_BLOCK], taps, npad, scale, &z[b0 * ELM_BLOCK]); break;
        }
    }
}

/* ---------------------------------------------------------------- AVX2 */

AVX2_TARGET void elm_forward_int8_avx2(const int8_t *w, const float *window, int taps, int npad,
                                       float step, float *z)
{
    /* per tap: the 4 inputs' hi and lo parts as 4 x int16 (64 bits each) */
    int64_t hi4[ELM_MAX_TAPS], lo4[ELM_MAX_TAPS];
    for (int t = 0; t < taps; t++) {
        uint16_t hi[4], lo[4];
        for (int i = 0; i < 4; i++) {
            const int32_t X = elm_x_fixed(window[4 * t + i]);
            hi[i] = (uint16_t)(X >> 15);            /* arithmetic shift: floor */
            lo[i] = (uint16_t)(X & 0x7fff);
        }
        hi4[t] = (int64_t)((uint64_t)hi[0] | (uint64_t)hi[1] << 16 | (uint64_t)hi[2] << 32 | (uint64_t)hi[3] << 48);
        lo4[t] = (int64_t)((uint64_t)lo[0] | (uint64_t)lo[1] << 16 | (uint64_t)lo[2] << 32 | (uint64_t)lo[3] << 48);
    }
    const float scale = elm_z_scale(step);
    for (int n0 = 0; n0 < npad; n0 += ELM_BLOCK) {
        /* 4 groups of 4 units; lane 2u holds inputs 0,1 of unit u, lane 2u+1 inputs 2,3 */
        __m256i ah[4], al[4];
        for (int g = 0; g < 4; g++)
            ah[g] = al[g] = _mm256_setzero_si256();
        for (int t = 0; t < taps; t++) {
            const int8_t *wt = &w[((long)t * npad + n0) * 4];
            const __m256i h = _mm256_set1_epi64x(hi4[t]), l = _mm256_set1_epi64x(lo4[t]);
            for (int g = 0; g < 4; g++) {
                const __m256i q = _mm256_cvtepi8_epi16(_mm_loadu_si128((const __m128i *)&wt[16 * g]));
                ah[g] = _mm256_add_epi32(ah[g], _mm256_madd_epi16(q, h));
                al[g] = _mm256_add_epi32(al[g], _mm256_madd_epi16(q, l));
            }
        }
        for (int g = 0; g < 4; g++) {
            int32_t h8[8], l8[8];
            _mm256_storeu_si256((__m256i *)h8, ah[g]);
            _mm256_storeu_si256((__m256i *)l8, al[g]);
            for (int u = 0; u < 4; u++) {
                const int64_t acc = ((int64_t)h8[2 * u] + h8[2 * u + 1]) * 32768 + l8[2 * u] + l8[2 * u + 1];
                z[n0 + 4 * g + u] = (float)acc * scale;
            }
        }
    }
}

#endif
