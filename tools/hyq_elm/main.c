/*
 * hyq_elm - train and run the firmware ELM offline on a CSV of GRFs and targets.
 *
 *   ./hyq_elm --train-until=SECONDS [--hidden=N] [--taps=M] [--alpha=A] [--seed=S]
 *             [--input-mode=grf|grf-binary] [--bias=B] < in.csv > out.csv
 *
 * in.csv: header, columns t,u0..u3,y0..y15 (time [s], 4 GRFs [N], 16 targets in
 * the order of firmware/elm.h), one row per tick.  Rows with t < SECONDS train
 * (the a-posteriori prediction is written), all rows predict.  out.csv:
 * t,yhat0..yhat15.  stderr: NRMSE of the rows after the cut (paper-notes 9.10:
 * one RMSE over all 16 channels / overall range of targets and predictions).
 * Errors (bad option, bad value, bad CSV) -> one line on stderr, exit 2.
 */
#include <errno.h>
#include <limits.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "csv_reader.h"
#include "elm.h"

static const char usage[] =
    "usage: hyq_elm --train-until=SECONDS [--hidden=N] [--taps=M] [--alpha=A] [--seed=S]\n"
    "               [--input-mode=grf|grf-binary] [--bias=B] < in.csv > out.csv\n"
    "  in.csv   header + columns t,u0..u3 (GRF [N]),y0..y15 (targets), one row per tick\n"
    "  out.csv  t,yhat0..yhat15; trains on rows with t < SECONDS, predicts on all rows\n"
    "  --hidden=N       hidden tanh units, 1..%d (default 80)\n"
    "  --taps=M         time-buffer length, 1..%d (default 80)\n"
    "  --alpha=A        RLS P0 = I/A, A > 0 (default 1)\n"
    "  --seed=S         seed of the random input weights, 0..4294967295 (default 12)\n"
    "  --input-mode=grf|grf-binary  raw GRFs (paper) or 11-sample mean > 60 N (robot code)\n"
    "  --bias=B         constant bias input (default 0; 0.5 with grf-binary)\n"
    "  NRMSE of the rows with t >= SECONDS is printed on stderr.\n";

static elm_t net;                 /* ~125 kB: not on the stack */

static int die(const char *fmt, const char *a, const char *b)
{
    fprintf(stderr, "hyq_elm: ");
    fprintf(stderr, fmt, a, b);
    fputc('\n', stderr);
    return 2;
}

static int parse_long(const char *s, long lo, long hi, long *out)
{
    char *end;
    errno = 0;
    long v = strtol(s, &end, 10);
    if (*s == '\0' || *end != '\0' || errno || v < lo || v > hi) return -1;
    *out = v;
    return 0;
}

static int parse_double(const char *s, double *out)
{
    char *end;
    errno = 0;
    double v = strtod(s, &end);
    if (*s == '\0' || *end != '\0' || errno || !isfinite(v)) return -1;
    *out = v;
    return 0;
}

int main(int argc, char **argv)
{
    elm_config_t cfg;
    elm_config_default(&cfg);
    double train_until = NAN, bias = NAN;
    char msg[64];

    for (int i = 1; i < argc; i++) {
        const char *arg = argv[i];
        if (strcmp(arg, "--help") == 0 || strcmp(arg, "-h") == 0) {
            printf(usage, ELM_MAX_HIDDEN, ELM_MAX_TAPS);
            return 0;
        }
        const char *eq = strchr(arg, '=');
        if (strncmp(arg, "--", 2) != 0 || !eq)
            return die("unknown option or missing =VALUE: '%s'%s (see --help)", arg, "");
        size_t klen = (size_t)(eq - arg);
        const char *val = eq + 1;
        long l;
        double d;
#define KEY(k) (klen == strlen(k) && strncmp(arg, k, klen) == 0)
        if (KEY("--train-until")) {
            if (parse_double(val, &d) || d < 0.0)
                return die("invalid value for --train-until: '%s'%s (expected seconds >= 0)", val, "");
            train_until = d;
        } else if (KEY("--hidden")) {
            snprintf(msg, sizeof msg, " (expected an integer 1..%d)", ELM_MAX_HIDDEN);
            if (parse_long(val, 1, ELM_MAX_HIDDEN, &l))
                return die("invalid value for --hidden: '%s'%s", val, msg);
            cfg.hidden = (int)l;
        } else if (KEY("--taps")) {
            snprintf(msg, sizeof msg, " (expected an integer 1..%d)", ELM_MAX_TAPS);
            if (parse_long(val, 1, ELM_MAX_TAPS, &l))
                return die("invalid value for --taps: '%s'%s", val, msg);
            cfg.taps = (int)l;
        } else if (KEY("--alpha")) {
            if (parse_double(val, &d) || !(d > 0.0) || !isfinite((float)d) || (float)d == 0.0f)
                return die("invalid value for --alpha: '%s'%s (expected a number > 0)", val, "");
            cfg.alpha = (float)d;
        } else if (KEY("--seed")) {
            if (parse_long(val, 0, 4294967295L, &l))
                return die("invalid value for --seed: '%s'%s (expected an integer 0..4294967295)", val, "");
            cfg.seed = (uint32_t)l;
        } else if (KEY("--input-mode")) {
            if (strcmp(val, "grf") == 0) cfg.input_mode = ELM_INPUT_GRF;
            else if (strcmp(val, "grf-binary") == 0) cfg.input_mode = ELM_INPUT_GRF_BINARY;
            else return die("invalid value for --input-mode: '%s'%s (expected grf or grf-binary)", val, "");
        } else if (KEY("--bias")) {
            if (parse_double(val, &d))
                return die("invalid value for --bias: '%s'%s (expected a number)", val, "");
            bias = d;
        } else {
            char key[64];
            snprintf(key, sizeof key, "%.*s", (int)(klen < 60 ? klen : 60), arg);
            return die("unknown option '%s'%s (see --help)", key, "");
        }
#undef KEY
    }
    if (isnan(train_until))
        return die("missing required option --train-until=SECONDS%s%s", "", "");
    cfg.bias = !isnan(bias) ? (float)bias : (cfg.input_mode == ELM_INPUT_GRF_BINARY ? 0.5f : 0.0f);
    if (elm_init(&net, &cfg) != 0)
        return die("invalid network configuration%s%s", "", "");

    static const char *const cols[21] = {
        "t", "u0", "u1", "u2", "u3", "y0", "y1", "y2", "y3", "y4", "y5", "y6", "y7", "y8",
        "y9", "y10", "y11", "y12", "y13", "y14", "y15"};
    csv_table_t tab;
    char err[160];
    if (csv_read(stdin, cols, 21, &tab, err, sizeof err) != 0)
        return die("stdin %s%s", err, "");

    printf("t");
    for (int o = 0; o < ELM_NUM_OUTPUTS; o++) printf(",yhat%d", o);
    printf("\n");
    double se = 0.0, lo = INFINITY, hi = -INFINITY;
    long ntest = 0;
    for (long r = 0; r < tab.rows; r++) {
        const double *row = &tab.data[r * 21];
        float grf[4], y[16], yh[16];
        for (int i = 0; i < 4; i++) grf[i] = (float)row[1 + i];
        for (int o = 0; o < 16; o++) y[o] = (float)row[5 + o];
        const int train = row[0] < train_until;
        elm_step(&net, grf, train ? y : NULL, train, yh);
        printf("%.9g", row[0]);
        for (int o = 0; o < 16; o++) printf(",%.7g", (double)yh[o]);
        printf("\n");
        if (!train) {
            for (int o = 0; o < 16; o++) {
                const double dv = (double)yh[o] - (double)y[o];
                se += dv * dv;
                lo = fmin(lo, fmin((double)y[o], (double)yh[o]));
                hi = fmax(hi, fmax((double)y[o], (double)yh[o]));
            }
            ntest++;
        }
    }
    csv_free(&tab);
    if (fflush(stdout) != 0)
        return die("cannot write the output%s%s", "", "");
    if (ntest > 0 && hi > lo)
        fprintf(stderr, "NRMSE %.6f over %ld rows with t >= %g (%ld training rows)\n",
                sqrt(se / (16.0 * (double)ntest)) / (hi - lo), ntest, train_until, tab.rows - ntest);
    else
        fprintf(stderr, "NRMSE n/a: no rows with t >= %g\n", train_until);
    return 0;
}
