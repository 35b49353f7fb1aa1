/*
 * test_sim_errors.c - hyq_sim_create refuses bad input with NULL and a
 * one-line message, never aborting: missing or unparsable URDF, a URDF
 * lacking a needed joint, bad configuration values.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "sim_test_util.h"

static void expect_refused(const world_options_t *c, const char *needle)
{
    char err[256];
    memset(err, 'x', sizeof err);
    hyq_sim_t *s = hyq_sim_create(c, err, sizeof err);
    assert_null(s);
    assert_non_null(memchr(err, '\0', sizeof err));
    assert_true(strlen(err) > 10);
    assert_null(strchr(err, '\n'));
    if (!strstr(err, needle)) print_error("message \"%s\" lacks \"%s\"\n", err, needle);
    assert_non_null(strstr(err, needle));
}

/* A scratch file's path in $TMPDIR (make exports build/tmp, which exists in
 * every build, the sanitizer one under build/san included; this test's own
 * object directory may not exist yet when the groups run in parallel). */
static const char *scratch(const char *name)
{
    static char path[512];
    const char *dir = getenv("TMPDIR");
    snprintf(path, sizeof path, "%s/%s", dir && dir[0] ? dir : "/tmp", name);
    return path;
}

/* Copy of the URDF with one substring replaced, in a temporary file. */
static void write_edited_urdf(const char *path, const char *from, const char *to)
{
    FILE *in = fopen(test_urdf(), "rb");
    assert_non_null(in);
    static char buf[1 << 17];
    size_t n = fread(buf, 1, sizeof buf - 1, in);
    fclose(in);
    buf[n] = '\0';
    char *hit = strstr(buf, from);
    assert_non_null(hit);
    FILE *out = fopen(path, "wb");
    assert_non_null(out);
    fwrite(buf, 1, (size_t)(hit - buf), out);
    fputs(to, out);
    fputs(hit + strlen(from), out);
    fclose(out);
}

static void test_missing_urdf(void **state)
{
    (void)state;
    world_options_t c = test_config();
    c.urdf_path = "/nonexistent/hyq.urdf";
    expect_refused(&c, "URDF");
    c.urdf_path = NULL;
    expect_refused(&c, "URDF");
}

static void test_unparsable_urdf(void **state)
{
    (void)state;
    const char *path = scratch("garbage.urdf");
    FILE *f = fopen(path, "w");
    assert_non_null(f);
    fputs("<robot name=\"x\"><link name=", f);
    fclose(f);
    world_options_t c = test_config();
    c.urdf_path = path;
    expect_refused(&c, "URDF");
    remove(path);
}

/* A UTF-8 lead byte at the end made TinyXML read past the text (fuzz_urdf):
 * the reader refuses text that is not UTF-8 before the XML parser sees it. */
static void test_urdf_that_is_not_utf8(void **state)
{
    (void)state;
    const char *path = scratch("latin1.urdf");
    write_edited_urdf(path, "</robot>", "</robot>\xc4\xc4");
    world_options_t c = test_config();
    c.urdf_path = path;
    expect_refused(&c, "not UTF-8");
    remove(path);
}

static void test_urdf_lacking_a_joint(void **state)
{
    (void)state;
    const char *path = scratch("renamed_joint.urdf");
    world_options_t c = test_config();
    c.urdf_path = path;
    /* The RH knee joint renamed. */
    write_edited_urdf(path, "\"rh_kfe_joint\" type=\"revolute\"", "\"rh_knee\" type=\"revolute\"");
    expect_refused(&c, "rh_kfe_joint");
    /* Present but welded. */
    write_edited_urdf(path, "\"lf_hfe_joint\" type=\"revolute\"", "\"lf_hfe_joint\" type=\"fixed\"");
    expect_refused(&c, "lf_hfe_joint");
    remove(path);
}

static void test_bad_config_values(void **state)
{
    (void)state;
    world_options_t c;
    c = test_config(); c.physics_dt = 0.0;         expect_refused(&c, "physics_dt");
    c = test_config(); c.physics_dt = -1e-3;       expect_refused(&c, "physics_dt");
    c = test_config(); c.substeps = 0;             expect_refused(&c, "substeps");
    c = test_config(); c.quickstep_iters = 0;      expect_refused(&c, "quickstep_iters");
    c = test_config(); c.solver = 2;               expect_refused(&c, "solver");
    c = test_config(); c.grf_noise_std = -1.0;     expect_refused(&c, "grf_noise_std");
    c = test_config(); c.encoder_noise_std = -1e-3; expect_refused(&c, "encoder_noise_std");
    c = test_config(); c.init_perturb = -0.1;      expect_refused(&c, "init_perturb");
    assert_null(hyq_sim_create(NULL, NULL, 0));    /* no message buffer: still no crash */
}

static void test_short_message_buffer_is_truncated(void **state)
{
    (void)state;
    world_options_t c = test_config();
    c.substeps = 0;
    char err[8];
    memset(err, 'x', sizeof err);
    assert_null(hyq_sim_create(&c, err, sizeof err));
    assert_int_equal(strlen(err), sizeof err - 1);
}

static void test_good_config_gives_empty_message(void **state)
{
    (void)state;
    world_options_t c = test_config();
    char err[64] = "stale";
    hyq_sim_t *s = hyq_sim_create(&c, err, sizeof err);
    assert_non_null(s);
    assert_string_equal(err, "");
    hyq_sim_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_missing_urdf),
        cmocka_unit_test(test_unparsable_urdf),
        cmocka_unit_test(test_urdf_that_is_not_utf8),
        cmocka_unit_test(test_urdf_lacking_a_joint),
        cmocka_unit_test(test_bad_config_values),
        cmocka_unit_test(test_short_message_buffer_is_truncated),
        cmocka_unit_test(test_good_config_gives_empty_message),
    };
    return cmocka_run_group_tests_name("sim_errors", tests, NULL, NULL);
}
