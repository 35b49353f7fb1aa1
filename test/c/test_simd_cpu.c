/* test_simd_cpu.c - the kernel choice (firmware/simd.c) for CPUs this machine
 * is not: on x86-64, __builtin_cpu_supports reads libgcc's table of the CPU's
 * features (__cpu_model, __cpu_features2), filled once at start-up; the test
 * writes other CPUs into it (no AVX2; AVX2 only; AVX-512 with each of its
 * four subsets missing in turn; all of them) and restores the real one.
 * Which bit means which feature is libgcc's business: the test finds each
 * by setting one bit at a time and asking __builtin_cpu_supports itself. */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <string.h>

#include "simd.h"

#if defined(__x86_64__) && defined(__GNUC__)
/* libgcc's table (gcc/common/config/i386/cpuinfo.h): vendor, type, subtype, then the
 * first word of features; more words in __cpu_features2.  clang declares __cpu_model
 * itself, and another declaration crashes clang 14 (with or without an asm label): its
 * builds (the sanitizers', MC/DC's) check the real CPU only; gcc's (test-c, coverage,
 * the mutation runner) the others too. */
#ifndef __clang__
#define FAKE_CPUS 1
extern struct {
    unsigned int vendor, type, subtype;
    unsigned int features[1];
} __cpu_model;
extern unsigned int __cpu_features2[];
#endif

enum { F_AVX2, F_AVX512F, F_AVX512BW, F_AVX512DQ, F_AVX512VNNI, F_COUNT };

static int asks(int f)
{
    switch (f) {
    case F_AVX2: return __builtin_cpu_supports("avx2") != 0;
    case F_AVX512F: return __builtin_cpu_supports("avx512f") != 0;
    case F_AVX512BW: return __builtin_cpu_supports("avx512bw") != 0;
    case F_AVX512DQ: return __builtin_cpu_supports("avx512dq") != 0;
    default: return __builtin_cpu_supports("avx512vnni") != 0;
    }
}

#ifdef FAKE_CPUS
static unsigned int *word_of[F_COUNT];
static unsigned int bit_of[F_COUNT];

static void find_bits(void)
{
    unsigned int *words[2] = {&__cpu_model.features[0], &__cpu_features2[0]};
    for (int f = 0; f < F_COUNT; f++)
        word_of[f] = NULL;
    for (int w = 0; w < 2; w++)
        for (int b = 0; b < 32; b++) {
            *words[0] = 0u;
            *words[1] = 0u;
            *words[w] = 1u << b;
            for (int f = 0; f < F_COUNT; f++)
                if (asks(f)) {
                    assert_null(word_of[f]);            /* one bit per feature */
                    word_of[f] = words[w];
                    bit_of[f] = 1u << b;
                }
        }
    for (int f = 0; f < F_COUNT; f++)
        assert_non_null(word_of[f]);
}

/* the CPU with exactly the features in mask (bit f: feature f) */
static void pretend(unsigned mask)
{
    __cpu_model.features[0] = 0u;
    __cpu_features2[0] = 0u;
    for (int f = 0; f < F_COUNT; f++)
        if (mask & (1u << f))
            *word_of[f] |= bit_of[f];
}
#endif

static void expect(int sse2, int avx2, int avx512)
{
    assert_int_equal(hyq_kernel_available(HYQ_KERNEL_PORTABLE), 1);
    assert_int_equal(hyq_kernel_available(HYQ_KERNEL_SSE2), sse2);
    assert_int_equal(hyq_kernel_available(HYQ_KERNEL_AVX2), avx2);
    assert_int_equal(hyq_kernel_available(HYQ_KERNEL_AVX512), avx512);
    assert_int_equal(hyq_kernel_available(HYQ_KERNEL_COUNT), 0);
    assert_int_equal(hyq_kernel_available((hyq_kernel_t)255), 0);
    const hyq_kernel_t want = avx512 ? HYQ_KERNEL_AVX512 : avx2 ? HYQ_KERNEL_AVX2
                              : sse2 ? HYQ_KERNEL_SSE2 : HYQ_KERNEL_PORTABLE;
    assert_int_equal(hyq_kernel_best(), want);
}

static void test_choice_on_other_cpus(void **state)
{
    (void)state;
    const int real_avx2 = asks(F_AVX2);
    const int real_512 = asks(F_AVX512F) && asks(F_AVX512BW) && asks(F_AVX512DQ) && asks(F_AVX512VNNI);
#ifdef HYQ_HAVE_X86_KERNELS
    const int x86 = 1;
#else
    const int x86 = 0;                                  /* -DHYQ_PORTABLE_ONLY: the C alone */
#endif
#ifdef FAKE_CPUS
    const unsigned int real0 = __cpu_model.features[0], real2 = __cpu_features2[0];
    find_bits();
    const unsigned all512 = (1u << F_AVX512F) | (1u << F_AVX512BW) | (1u << F_AVX512DQ) | (1u << F_AVX512VNNI);
    pretend(0u);
    expect(x86, 0, 0);
    pretend(1u << F_AVX2);
    expect(x86, x86, 0);
    pretend((1u << F_AVX2) | all512);
    expect(x86, x86, x86);
    pretend(all512);
    expect(x86, 0, x86);
    for (int f = F_AVX512F; f <= F_AVX512VNNI; f++) {   /* AVX-512 wants all four subsets */
        pretend(((1u << F_AVX2) | all512) & ~(1u << f));
        expect(x86, x86, 0);
        pretend(1u << f);
        expect(x86, 0, 0);
    }
    __cpu_model.features[0] = real0;
    __cpu_features2[0] = real2;
#endif
    expect(x86, x86 && real_avx2, x86 && real_512);
}
#else
/* elsewhere only the portable C */
static void test_choice_on_other_cpus(void **state)
{
    (void)state;
    assert_int_equal(hyq_kernel_best(), HYQ_KERNEL_PORTABLE);
    for (int k = 1; k <= 255; k++)
        assert_int_equal(hyq_kernel_available((hyq_kernel_t)k), 0);
}
#endif

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_choice_on_other_cpus),
    };
    return cmocka_run_group_tests_name("simd_cpu", tests, NULL, NULL);
}
