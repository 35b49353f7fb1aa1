/* test_arm_replay.c - the embedded-target check (docs/embedded.md).
 *
 * The Cortex-M4F image runs under qemu (mps2-an386, semihosting) over a
 * sequence recorded from a real short trial (build/arm/trial_seq.bin); the host
 * build of the same harness runs over the same sequence; their outputs must
 * agree within the tolerances below.  Also: the host replay reproduces the live
 * trial exactly, and the image cannot link anything that uses the heap.
 *
 * Tolerances (max abs difference over every tick and channel).  Both builds
 * round the same way (-ffp-contract=off on the target, no FMA on x86-64), so
 * what differs is libm: newlib and glibc tanhf/sinf/cosf/sqrtf... differ by an
 * ulp here and there.  The network output carries that as ~1e-6 relative;
 * the torques carry more because the trunk controller's damped force solve
 * (lambda^2 = 1e-4 against eigenvalues up to 4, rank 5 in two-leg stance)
 * amplifies an ulp of its inputs ~1e4 times: measured 0.021 N m of 132 N m.
 */
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/wait.h>

#include "replay_format.h"

#define TOL_Y_PRED 1e-4   /* rad, rad/s: network output (measured 1.1e-5) */
#define TOL_Q_DES  1e-5   /* rad: joint references (measured 7e-7) */
#define TOL_TAU    0.1    /* N m: torque command (measured 0.021) */
#define TOL_NRMSE  1e-5   /* (measured 2e-7) */
/* The firmware's fast tanh against newlib's tanhf, both on the target: the
 * approximation's 1.3e-7 error moves the network output by about as much as
 * libm vs libm. */
#define TOL_FAST_Y_PRED 1e-4   /* (measured 1.05e-5) */

#define SEQ ARM_DIR "/trial_seq.bin"
#define OUT ARM_DIR "/test/"

typedef struct {
    replay_out_header_t h;
    replay_out_tick_t *t;
    replay_out_trailer_t trl;
    int has_trailer;
} out_file_t;

static int run(const char *cmd)
{
    const int rc = system(cmd);
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

static void run_host(const char *variant, const char *out, int target)
{
    char cmd[1024];
    snprintf(cmd, sizeof(cmd), "%s/%s/hyq_replay_host %s %s%s", ARM_DIR, variant, SEQ, out, target ? " target" : "");
    assert_int_equal(run(cmd), 0);
}

/* -icount shift=0: one ns of virtual time per instruction, so the image's
 * SysTick-based counter counts instructions (insn_counter.h). */
static void run_qemu(const char *variant, const char *out, int target)
{
    char cmd[1024];
    snprintf(cmd, sizeof(cmd),
             "timeout 300 %s -M mps2-an386 -nographic -monitor none -serial none -icount shift=0 "
             "-semihosting-config enable=on,target=native,arg=hyq_replay,arg=%s,arg=%s%s "
             "-kernel %s/%s/hyq_replay.elf",
             ARM_QEMU, SEQ, out, target ? ",arg=target" : "", ARM_DIR, variant);
    assert_int_equal(run(cmd), 0);
}

static void load(const char *path, out_file_t *f, int want_trailer)
{
    FILE *fp = fopen(path, "rb");
    assert_non_null(fp);
    assert_int_equal(fread(&f->h, sizeof(f->h), 1, fp), 1);
    assert_int_equal(f->h.magic, REPLAY_OUT_MAGIC);
    f->t = calloc(f->h.n_ticks, sizeof(*f->t));
    assert_non_null(f->t);
    assert_int_equal(fread(f->t, sizeof(*f->t), f->h.n_ticks, fp), f->h.n_ticks);
    f->has_trailer = fread(&f->trl, sizeof(f->trl), 1, fp) == 1;
    if (want_trailer) {
        assert_true(f->has_trailer);
        assert_int_equal(f->trl.magic, REPLAY_TRL_MAGIC);
    }
    fclose(fp);
}

static double max_diff(const float *a, const float *b, int n)
{
    double m = 0.0;
    for (int i = 0; i < n; i++) {
        const double d = fabs((double)a[i] - (double)b[i]);
        m = isnan(d) ? INFINITY : fmax(m, d);
    }
    return m;
}

typedef struct {
    double tau, y_pred, q_des, nrmse;
} diffs_t;

/* The tick kinds must be the same; returns the largest differences. */
static diffs_t compare(const out_file_t *a, const out_file_t *b)
{
    diffs_t d = { 0.0, 0.0, 0.0, 0.0 };
    assert_int_equal(a->h.n_ticks, b->h.n_ticks);
    for (uint32_t k = 0; k < a->h.n_ticks; k++) {
        const replay_out_tick_t *x = &a->t[k], *y = &b->t[k];
        assert_int_equal(x->tick, y->tick);
        assert_int_equal(x->phase, y->phase);
        assert_int_equal(x->trained, y->trained);
        assert_int_equal(x->net_drives, y->net_drives);
        assert_int_equal(x->net_runs, y->net_runs);
        d.tau = fmax(d.tau, max_diff(x->tau, y->tau, HYQ_NUM_JOINTS));
        d.y_pred = fmax(d.y_pred, max_diff(x->y_pred, y->y_pred, ELM_NUM_OUTPUTS));
        d.q_des = fmax(d.q_des, max_diff(x->q_des, y->q_des, HYQ_NUM_JOINTS));
        d.nrmse = fmax(d.nrmse, max_diff(&x->nrmse, &y->nrmse, 1));
    }
    return d;
}

static void free_out(out_file_t *f)
{
    free(f->t);
    f->t = NULL;
}

static void assert_within_tolerance(const char *what, const diffs_t *d, double tol_y)
{
    printf("%s: max |diff| tau %.3g N m, y_pred %.3g, q_des %.3g rad, nrmse %.3g\n", what, d->tau, d->y_pred,
           d->q_des, d->nrmse);
    assert_true(d->tau <= TOL_TAU);
    assert_true(d->y_pred <= tol_y);
    assert_true(d->q_des <= TOL_Q_DES);
    assert_true(d->nrmse <= TOL_NRMSE);
}

/* The image measured itself: instructions on every tick, stack within budget. */
static void assert_target_run_sane(const out_file_t *f)
{
    assert_int_equal(f->h.counts_insns, 1);
    assert_int_equal(f->trl.insns_per_count_x1000, 40000);   /* 1 GHz icount / 25 MHz SysTick */
    assert_true(f->trl.stack_used_bytes > 0u);
    assert_true(f->trl.stack_used_bytes < f->trl.stack_size_bytes);
    for (uint32_t k = 0; k < f->h.n_ticks; k++)
        assert_true(f->t[k].insns > 0u);
    printf("target: stack %u of %u bytes\n", f->trl.stack_used_bytes, f->trl.stack_size_bytes);
}

static int setup(void **state)
{
    (void)state;
    return run("mkdir -p " OUT) == 0 ? 0 : -1;
}

/* The replay feeds the controller exactly what it saw live. */
static void test_host_replay_reproduces_live_run(void **state)
{
    (void)state;
    run_host("std", OUT "host_std_trial.bin", 0);
    out_file_t live, host;
    load(ARM_DIR "/trial_live.bin", &live, 0);
    load(OUT "host_std_trial.bin", &host, 1);
    assert_true(live.h.n_ticks >= 1000u);
    const diffs_t d = compare(&live, &host);
    assert_true(d.tau == 0.0 && d.y_pred == 0.0 && d.q_des == 0.0 && d.nrmse == 0.0);
    /* the sequence holds every kind of tick */
    int kinds[3] = { 0, 0, 0 };
    for (uint32_t k = 0; k < host.h.n_ticks; k++)
        kinds[!host.t[k].net_runs ? 0 : host.t[k].trained ? 1 : 2]++;
    assert_true(kinds[0] > 0 && kinds[1] > 0 && kinds[2] > 0);
    free_out(&live);
    free_out(&host);
}

static void check_variant(const char *variant, int target, double tol_y)
{
    char host_path[256], arm_path[256], what[64];
    snprintf(host_path, sizeof(host_path), OUT "host_%s_%s.bin", variant, target ? "target" : "trial");
    snprintf(arm_path, sizeof(arm_path), OUT "arm_%s_%s.bin", variant, target ? "target" : "trial");
    snprintf(what, sizeof(what), "%s %s: arm vs host", variant, target ? "target mode" : "trial");
    run_host(variant, host_path, target);
    run_qemu(variant, arm_path, target);
    out_file_t host, arm;
    load(host_path, &host, 1);
    load(arm_path, &arm, 1);
    assert_int_equal(arm.h.fast_tanh, strcmp(variant, "libm") != 0);
    assert_target_run_sane(&arm);
    const diffs_t d = compare(&arm, &host);
    assert_within_tolerance(what, &d, tol_y);
    free_out(&host);
    free_out(&arm);
}

static void test_arm_trial_matches_host(void **state)
{
    (void)state;
    check_variant("std", 0, TOL_Y_PRED);
}

static void test_arm_target_mode_matches_host(void **state)
{
    (void)state;
    check_variant("std", 1, TOL_Y_PRED);
}

/* The build options: libm's tanhf, and W_in in float32. */
static void test_arm_libm_tanh_matches_host_libm_tanh(void **state)
{
    (void)state;
    check_variant("libm", 0, TOL_Y_PRED);
}

static void test_arm_float_w_in_matches_host_float_w_in(void **state)
{
    (void)state;
    check_variant("wfloat", 0, TOL_Y_PRED);
}

/* What the approximation costs in accuracy, controller-wide. */
static void test_fast_tanh_close_to_libm_tanh(void **state)
{
    (void)state;
    out_file_t std_run, fast_run;
    run_qemu("libm", OUT "arm_libm_trial2.bin", 0);
    run_qemu("std", OUT "arm_std_trial2.bin", 0);
    load(OUT "arm_libm_trial2.bin", &std_run, 1);
    load(OUT "arm_std_trial2.bin", &fast_run, 1);
    const diffs_t d = compare(&fast_run, &std_run);
    printf("arm fast tanh vs libm tanhf: max |diff| tau %.3g N m, y_pred %.3g\n", d.tau, d.y_pred);
    assert_true(d.y_pred <= TOL_FAST_Y_PRED);
    assert_true(d.tau <= TOL_TAU);
    free_out(&std_run);
    free_out(&fast_run);
}

/* "No heap": the image's link line refuses malloc (no _sbrk) but links the
 * same code without it. */
static void test_heap_use_fails_to_link(void **state)
{
    (void)state;
    const char *log = OUT "heap_probe.log";
    char cmd[2048];
    snprintf(cmd, sizeof(cmd), "%s -o " OUT "heap_probe_control.elf %s/heap_probe_control.o %s", ARM_LINK, ARM_DIR,
             ARM_LIBS);
    assert_int_equal(run(cmd), 0);
    snprintf(cmd, sizeof(cmd), "%s -o " OUT "heap_probe.elf %s/heap_probe.o %s > %s 2>&1", ARM_LINK, ARM_DIR,
             ARM_LIBS, log);
    assert_int_not_equal(run(cmd), 0);
    snprintf(cmd, sizeof(cmd), "grep -q \"undefined reference to \\`_sbrk'\" %s", log);
    assert_int_equal(run(cmd), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_host_replay_reproduces_live_run),
        cmocka_unit_test(test_arm_trial_matches_host),
        cmocka_unit_test(test_arm_target_mode_matches_host),
        cmocka_unit_test(test_arm_libm_tanh_matches_host_libm_tanh),
        cmocka_unit_test(test_arm_float_w_in_matches_host_float_w_in),
        cmocka_unit_test(test_fast_tanh_close_to_libm_tanh),
        cmocka_unit_test(test_heap_use_fails_to_link),
    };
    return cmocka_run_group_tests_name("arm_replay", tests, setup, NULL);
}
