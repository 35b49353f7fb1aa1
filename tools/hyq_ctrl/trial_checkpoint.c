/* trial_checkpoint.c - a trial's checkpoint files and --resume (see trial_checkpoint.h). */
#include "trial_checkpoint.h"

#include <errno.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "checkpoint.h"
#include "ctrl_checkpoint.h"
#include "hyq_timing.h"

/* ---------------------------------------------------------------- the TRIA section */
typedef struct {
    uint64_t tick;                       /* the next tick to run */
    char args[CTRL_TRIAL_ARGS_BYTES];    /* ctrl_options_t.trial_args */
    uint32_t args_len, n_args;
    char log_path[PATH_MAX];             /* the log the events are in (absolute) */
    uint64_t log_from, log_to;           /* their bytes: after the options record, up to the checkpoint */
    uint64_t log_events;                 /* the log's event count at the checkpoint */
    uint8_t log_sha[CKPT_DIGEST_LEN];    /* SHA-256 of those bytes */
    uint8_t trace_sha[CKPT_DIGEST_LEN];  /* --latency-trace: its rows as read (the file may change) */
    trial_metrics_t metrics;
} trial_state_t;

/* The rows of a latency trace (none: the digest of nothing).  0, or -1. */
static int trace_digest(const latency_trace_t *t, uint8_t digest[CKPT_DIGEST_LEN])
{
    ckpt_io_t io;
    if (ckpt_io_hash_begin(&io) != 0)
        return -1;
    uint32_t rows = t->rows;
    ckpt_io_u32(&io, &rows, 1);
    if (rows > 0) {
        ckpt_io_u32(&io, t->lag, rows);
        ckpt_io_u8(&io, t->reads, rows);
    }
    ckpt_io_hash_end(&io, digest);
    return 0;
}

static void series_io(ckpt_io_t *io, phase_series_t *s)
{
    ckpt_io_int(io, &s->n, 1);
    ckpt_io_f64(io, &s->first, 1);
    ckpt_io_f64(io, &s->last, 1);
    ckpt_io_f64(io, &s->max_dev, 1);
    ckpt_io_f64(io, &s->st, 1);
    ckpt_io_f64(io, &s->sp, 1);
    ckpt_io_f64(io, &s->stt, 1);
    ckpt_io_f64(io, &s->stp, 1);
}

static void window_io(ckpt_io_t *io, struct gait_window *g)
{
    ckpt_io_f64(io, &g->t0, 1);
    ckpt_io_f64(io, &g->t1, 1);
    ckpt_io_f64(io, &g->t_start, 1);
    ckpt_io_f64(io, &g->acc[0][0], HYQ_NUM_LEGS * 2);
    ckpt_io_u32(io, &g->n, 1);
    for (int l = 0; l < HYQ_NUM_LEGS; l++)
        series_io(io, &g->phase[l]);
    ckpt_io_u64(io, &g->ticks, 1);
    ckpt_io_u64(io, g->unloaded_ticks, HYQ_NUM_LEGS);
    ckpt_io_f64(io, &g->stance_grf_sum, 1);
    ckpt_io_u64(io, &g->stance_ticks, 1);
    ckpt_io_f64(io, &g->cross[0][0], METRICS_PAIRS * 2);
    ckpt_io_u64(io, &g->clamped_ticks, 1);
    ckpt_io_u64(io, &g->saturated_ticks, 1);
    ckpt_io_u64(io, &g->limit_known_ticks, 1);
    ckpt_io_u64(io, &g->height_out_ticks, 1);
    ckpt_io_u64(io, &g->height_known_ticks, 1);
}

/* Every member of trial_metrics_t (a new one needs its line: the tripwire). */
_Static_assert(sizeof(trial_metrics_t) == 1344, "trial_metrics_t changed: carry the new member in metrics_io");
static void metrics_io(ckpt_io_t *io, trial_metrics_t *m)
{
    ckpt_io_f64(io, &m->dt, 1);
    ckpt_io_f64(io, &m->target_freq_hz, 1);
    ckpt_io_f64(io, m->sq, 3);
    ckpt_io_u64(io, m->n, 3);
    ckpt_io_f64(io, &m->y_lo, 1);
    ckpt_io_f64(io, &m->y_hi, 1);
    ckpt_io_f64(io, &m->y_lo_all, 1);
    ckpt_io_f64(io, &m->y_hi_all, 1);
    ckpt_io_u32(io, &m->win_len, 1);
    window_io(io, &m->test);
    window_io(io, &m->after);
    ckpt_io_f64(io, &m->height_ref, 1);
    ckpt_io_f64(io, &m->drift_t0, 1);
    ckpt_io_f64(io, &m->drift_t1, 1);
    ckpt_io_u32(io, &m->win_n, 1);
    ckpt_io_f64(io, &m->slip_t_start, 1);
    ckpt_io_f64(io, &m->acc_pred[0][0], 4);
    ckpt_io_f64(io, &m->acc_tgt[0][0], 4);
    ckpt_io_f64(io, m->slip_foot, 2);
    series_io(io, &m->slip);
    ckpt_io_f64(io, &m->fall_min_height, 1);
    ckpt_io_f64(io, &m->fall_max_tilt, 1);
    ckpt_io_int(io, &m->fell, 1);
    ckpt_io_f64(io, &m->fall_time_s, 1);
}

static void trial_state_io(ckpt_io_t *io, void *state)
{
    trial_state_t *s = state;
    ckpt_io_u64(io, &s->tick, 1);
    ckpt_io_u8(io, (uint8_t *)s->args, sizeof(s->args));
    ckpt_io_u32(io, &s->args_len, 1);
    ckpt_io_u32(io, &s->n_args, 1);
    ckpt_io_u8(io, (uint8_t *)s->log_path, sizeof(s->log_path));
    ckpt_io_u64(io, &s->log_from, 1);
    ckpt_io_u64(io, &s->log_to, 1);
    ckpt_io_u64(io, &s->log_events, 1);
    ckpt_io_u8(io, s->log_sha, sizeof(s->log_sha));
    ckpt_io_u8(io, s->trace_sha, sizeof(s->trace_sha));
    metrics_io(io, &s->metrics);
}

static void trial_identity(uint8_t digest[CKPT_DIGEST_LEN]) { ckpt_sha256("hyq_ctrl trial", 14, digest); }

/* ---------------------------------------------------------------- writing */
static int fail(const char *what, const char *why)
{
    fprintf(stderr, "hyq_ctrl: %s: %s\n", what, why);
    return -1;
}

static int write_file(const char *path, const uint8_t *buf, size_t len)
{
    char tmp[PATH_MAX + 80];
    snprintf(tmp, sizeof(tmp), "%s.tmp", path);   /* renamed when whole: never half a checkpoint */
    FILE *f = fopen(tmp, "wb");
    const int ok = f && fwrite(buf, 1, len, f) == len;
    if (f && fclose(f) != 0)
        return -1;
    return ok && rename(tmp, path) == 0 ? 0 : -1;
}

int trial_checkpoint_write(trial_t *t, uint64_t tick)
{
    const ctrl_options_t *o = t->opt;
    static trial_state_t s;   /* large: static, one trial per process */
    memset(&s, 0, sizeof(s));
    s.tick = tick;
    memcpy(s.args, o->trial_args, sizeof(s.args));
    s.args_len = o->trial_args_len;
    s.n_args = o->n_trial_args;
    char log[PATH_MAX + 32], err[512];
    snprintf(log, sizeof(log), "%s/trial.lcmlog", o->out_dir);
    if (!o->no_log && !realpath(log, s.log_path))   /* --no-log: "", no events to carry */
        return fail("--checkpoint-at", strerror(errno));
    const trial_log_pos_t at = trial_log_position(t->log);
    s.log_from = t->log_start.bytes;
    s.log_to = at.bytes;
    s.log_events = (uint64_t)at.events;
    if (!o->no_log && trial_log_digest(s.log_path, s.log_from, s.log_to, s.log_sha, err, sizeof(err)) != 0)
        return fail("--checkpoint-at", err);
    s.metrics = t->metrics;
    if (trace_digest(&o->trace, s.trace_sha) != 0)
        return fail("--checkpoint-at", "no SHA-256 for the latency trace");

    uint8_t id[CKPT_DIGEST_LEN];
    trial_identity(id);
    const size_t tria = ckpt_save_visit(NULL, 0, CKPT_KIND_TRIAL, id, trial_state_io, &s);
    const size_t ctrl = hyq_ctrl_checkpoint_size();
    const long hal = hal_checkpoint_save(&t->hal, NULL, 0);
    if (hal < 0)
        return fail("--checkpoint-at", t->hal.error);
    const size_t len = tria + ctrl + (size_t)hal;
    uint8_t *buf = malloc(len);
    if (!buf)
        return fail("--checkpoint-at", "out of memory");
    int rc = ckpt_save_visit(buf, tria, CKPT_KIND_TRIAL, id, trial_state_io, &s) == tria ? 0 : -1;
    if (rc == 0 && hyq_ctrl_checkpoint_save(&t->ctrl, buf + tria, ctrl, err, sizeof(err)) != 0)
        rc = fail("--checkpoint-at", err);
    if (rc == 0 && hal_checkpoint_save(&t->hal, buf + tria + ctrl, (size_t)hal) != hal)
        rc = fail("--checkpoint-at", t->hal.error);
    const char *dir = o->checkpoint_dir ? o->checkpoint_dir : o->out_dir;
    char path[PATH_MAX + 64];
    snprintf(path, sizeof(path), "%s/t%.3f.ckpt", dir, (double)tick * HYQ_TICK_S);
    if (rc == 0 && (trial_mkdir_p(dir) != 0 || write_file(path, buf, len) != 0)) {
        fprintf(stderr, "hyq_ctrl: --checkpoint-at: cannot write %s: %s\n", path, strerror(errno));
        rc = -1;
    }
    free(buf);
    return rc;
}

/* ---------------------------------------------------------------- resuming */
struct trial_resume {
    uint8_t *file;
    size_t len;
    const uint8_t *ctrl, *hal;          /* the sections after TRIA */
    size_t ctrl_len, hal_len;
    trial_state_t state;
    ctrl_options_t saved;               /* the checkpoint's own options */
};

static int refuse(const char *file, const char *why)
{
    fprintf(stderr, "hyq_ctrl: --resume=%s: %s\n", file, why);
    return -1;
}

static uint8_t *read_file(const char *path, size_t *len)
{
    FILE *f = fopen(path, "rb");
    if (!f)
        return NULL;
    uint8_t *buf = NULL;
    if (fseek(f, 0, SEEK_END) == 0) {
        const long n = ftell(f);
        if (n >= 0 && fseek(f, 0, SEEK_SET) == 0 && (buf = malloc((size_t)n + 1)) &&
            fread(buf, 1, (size_t)n, f) != (size_t)n) {
            free(buf);
            buf = NULL;
        }
        *len = n >= 0 ? (size_t)n : 0;
    }
    fclose(f);
    return buf;
}

/* The section at *at of the file (truncated: what is left, for ckpt_open's message). */
static const uint8_t *next_section(const trial_resume_t *r, size_t *at, size_t *len)
{
    const size_t left = r->len - *at, n = ckpt_section_len_at(r->file + *at, left);
    *len = n == 0 || n > left ? left : n;
    const uint8_t *p = r->file + *at;
    *at += *len;
    return p;
}

/* argv[0], the checkpoint's arguments, then argv[1..]'s (more = 0: only theirs). */
static int parse_with(ctrl_options_t *o, const trial_state_t *s, int more, int argc, char **argv)
{
    char *args[CTRL_TRIAL_ARGS_BYTES / 2 + 2];
    int n = 0;
    args[n++] = argv[0];
    for (uint32_t at = 0, k = 0; k < s->n_args && at < s->args_len; k++) {
        args[n++] = (char *)(s->args + at);
        at += (uint32_t)strlen(s->args + at) + 1;
    }
    for (int i = 1; more && i < argc && n < (int)(sizeof(args) / sizeof(args[0])); i++)
        args[n++] = argv[i];
    return ctrl_options_parse(o, n, args);
}

/* Every option that differs from the checkpoint's must act from its tick on, in both. */
static int check_options(const trial_resume_t *r, const ctrl_options_t *o, const char *file)
{
    const ctrl_options_t *old = &r->saved;
    const uint64_t k = r->state.tick;
    for (size_t i = 0; i < o->n_table; i++) {
        const cli_option_t *row = &o->table[i];
        if (cli_same_value(&old->table[i], row) || row->acts_from == &CLI_ACTS_NEVER)
            continue;
        char why[512];
        if (!row->acts_from) {
            snprintf(why, sizeof(why), "--%s differs from the checkpoint's and acts from the start: it would change "
                     "the trial before the checkpoint's %.3f s", row->name, (double)k * HYQ_TICK_S);
            return refuse(file, why);
        }
        /* the same field in the checkpoint's options */
        const uint32_t *theirs = (const uint32_t *)(const void *)((const char *)old +
                                                    ((const char *)row->acts_from - (const char *)o));
        const uint64_t from = *row->acts_from < *theirs ? *row->acts_from : *theirs;
        if (k > from) {
            snprintf(why, sizeof(why), "--%s differs from the checkpoint's and acts from %.3f s, before the "
                     "checkpoint's %.3f s: it would change the prefix", row->name, (double)from * HYQ_TICK_S,
                     (double)k * HYQ_TICK_S);
            return refuse(file, why);
        }
    }
    return 0;
}

trial_resume_t *trial_resume_open(ctrl_options_t *o, int argc, char **argv)
{
    const char *file = o->resume_path;
    trial_resume_t *r = calloc(1, sizeof(*r));
    if (!r) {
        refuse(file, "out of memory");
        return NULL;
    }
    char err[512];
    if (!(r->file = read_file(file, &r->len))) {
        refuse(file, strerror(errno));
        goto fail;
    }
    size_t at = 0, n;
    const uint8_t *tria = next_section(r, &at, &n);
    uint8_t id[CKPT_DIGEST_LEN];
    trial_identity(id);
    if (ckpt_restore_visit(tria, n, CKPT_KIND_TRIAL, id, trial_state_io, &r->state, err, sizeof(err)) != 0) {
        refuse(file, err);
        goto fail;
    }
    r->ctrl = next_section(r, &at, &r->ctrl_len);
    r->hal = r->file + at;
    r->hal_len = r->len - at;
    if (r->state.args_len > sizeof(r->state.args) || r->state.log_path[sizeof(r->state.log_path) - 1] != '\0') {
        refuse(file, "the trial checkpoint's arguments are damaged");
        goto fail;
    }
    r->state.args[sizeof(r->state.args) - 1] = '\0';
    if (parse_with(&r->saved, &r->state, 0, argc, argv) != 0 || parse_with(o, &r->state, 1, argc, argv) != 0)
        goto fail;
    if (check_options(r, o, file) != 0)
        goto fail;
    if (!r->state.log_path[0] && !o->no_log) {
        refuse(file, "its trial wrote no log (--no-log): resume it with --no-log");
        goto fail;
    }
    uint8_t trace_sha[CKPT_DIGEST_LEN];
    if (trace_digest(&o->trace, trace_sha) != 0 || memcmp(trace_sha, r->state.trace_sha, sizeof(trace_sha)) != 0) {
        refuse(file, "--latency-trace's rows differ from those the checkpoint was made with (the file changed)");
        goto fail;
    }
    char log[PATH_MAX + 32], real[PATH_MAX];
    snprintf(log, sizeof(log), "%s/trial.lcmlog", o->out_dir);
    if (realpath(log, real) && strcmp(real, r->state.log_path) == 0) {
        refuse(file, "--out is the checkpoint's own trial: give the resumed trial its own --out");
        goto fail;
    }
    return r;
fail:
    trial_resume_free(r);
    return NULL;
}

void trial_resume_free(trial_resume_t *r)
{
    if (!r)
        return;
    free(r->file);
    free(r);
}

const hyq_ctrl_config_t *trial_resume_config(const trial_resume_t *r) { return &r->saved.cfg; }

/* The metrics' windows that have not begun take the resumed options' bounds
 * (the disturbance's end moves the after window). */
static void resume_metrics(trial_t *t, const trial_resume_t *r)
{
    trial_metrics_t fresh;
    trial_start_metrics(t, &fresh);
    t->metrics = r->state.metrics;
    const double now = (double)r->state.tick * HYQ_TICK_S;
    if (now < t->metrics.after.t0 && now < fresh.after.t0)
        t->metrics.after = fresh.after;
    if (now < t->metrics.test.t0 && now < fresh.test.t0)
        t->metrics.test = fresh.test;
}

int trial_resume_state(trial_t *t, const trial_resume_t *r)
{
    const char *file = t->opt->resume_path;
    char err[512];
    if (hyq_ctrl_checkpoint_restore(&t->ctrl, r->ctrl, r->ctrl_len, err, sizeof(err)) != 0)
        return refuse(file, err), 2;
    t->ctrl.cfg = t->opt->cfg;   /* what differs acts only from here on (check_options) */
    if (hal_checkpoint_restore(&t->hal, r->hal, r->hal_len) != 0)
        return refuse(file, t->hal.error), 2;
    const trial_state_t *s = &r->state;
    if (trial_log_continue(t->log, s->log_path, s->log_from, s->log_to, (int64_t)s->log_events, s->log_sha, err,
                           sizeof(err)) != 0)
        return refuse(file, err), 2;
    resume_metrics(t, r);
    t->start_tick = s->tick;
    t->resumed = 1;
    return 0;
}
