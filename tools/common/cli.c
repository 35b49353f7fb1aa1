#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const cli_option_t *find(const cli_option_t *opts, size_t n, const char *name, size_t len)
{
    for (size_t i = 0; i < n; i++)
        if (strlen(opts[i].name) == len && strncmp(opts[i].name, name, len) == 0)
            return &opts[i];
    return NULL;
}

static int choice_index(const char *choices, const char *value)
{
    int idx = 0;
    const char *p = choices;
    size_t vlen = strlen(value);
    while (*p) {
        const char *bar = strchr(p, '|');
        size_t len = bar ? (size_t)(bar - p) : strlen(p);
        if (len == vlen && strncmp(p, value, len) == 0)
            return idx;
        idx++;
        p += len + (bar ? 1 : 0);
        if (!bar)
            break;
    }
    return -1;
}

/* A value as it may appear in a one-line message: control characters escaped,
 * long values cut (found by the fuzzer: "--speed=1\n" broke the line). */
static const char *printable(const char *v, char *buf, size_t len)
{
    size_t o = 0;
    for (const unsigned char *p = (const unsigned char *)v; *p && o + 5 < len; p++) {
        if (*p < 0x20 || *p == 0x7f)
            o += (size_t)snprintf(buf + o, len - o, "\\x%02x", *p);
        else
            buf[o++] = (char)*p;
    }
    buf[o] = '\0';
    return buf;
}

static int set_value(const cli_option_t *o, const char *raw, char *err, size_t errlen)
{
    char *end = NULL;
    char shown[128];
    const char *v = printable(raw, shown, sizeof(shown));
    switch (o->kind) {
    case CLI_FLAG:
        *(int *)o->dest = 1;
        return 0;
    case CLI_STRING:
        if (!*v) {
            snprintf(err, errlen, "--%s: empty value", o->name);
            return -1;
        }
        *(const char **)o->dest = raw;
        return 0;
    case CLI_LIST: {
        cli_list_t *l = o->dest;
        if (!*raw || l->n >= CLI_LIST_MAX) {
            snprintf(err, errlen, !*raw ? "--%s: empty value" : "--%s: at most %d times", o->name, CLI_LIST_MAX);
            return -1;
        }
        l->items[l->n++] = raw;
        return 0;
    }
    case CLI_CHOICE: {
        int idx = choice_index(o->choices, raw);
        if (idx < 0) {
            snprintf(err, errlen, "--%s: '%s' is not one of %s", o->name, v, o->choices);
            return -1;
        }
        *(int *)o->dest = idx;
        return 0;
    }
    case CLI_DOUBLE: {
        errno = 0;
        double d = strtod(raw, &end);
        if (!*raw || *end || errno == ERANGE || !isfinite(d)) {
            snprintf(err, errlen, "--%s: '%s' is not a number", o->name, v);
            return -1;
        }
        if (d < o->min || d > o->max) {
            snprintf(err, errlen, "--%s: %s is out of range [%g, %g]", o->name, v, o->min, o->max);
            return -1;
        }
        *(double *)o->dest = d;
        return 0;
    }
    case CLI_UINT: {
        errno = 0;
        if (!*raw || *raw == '-' || *raw == '+') {
            snprintf(err, errlen, "--%s: '%s' is not a non-negative integer", o->name, v);
            return -1;
        }
        unsigned long long u = strtoull(raw, &end, 10);
        if (*end || errno == ERANGE) {
            snprintf(err, errlen, "--%s: '%s' is not a non-negative integer", o->name, v);
            return -1;
        }
        if ((double)u < o->min || (double)u > o->max) {
            snprintf(err, errlen, "--%s: %s is out of range [%.0f, %.0f]", o->name, v, o->min, o->max);
            return -1;
        }
        *(uint64_t *)o->dest = (uint64_t)u;
        return 0;
    }
    }
    return -1;
}

int cli_parse(int argc, char **argv, const cli_option_t *opts, size_t n, char *err, size_t errlen)
{
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0)
            return 1;
        if (strncmp(a, "--", 2) != 0) {
            char shown[128];
            snprintf(err, errlen, "unexpected argument '%s' (options start with --)",
                     printable(a, shown, sizeof(shown)));
            return -1;
        }
        const char *name = a + 2;
        const char *eq = strchr(name, '=');
        size_t len = eq ? (size_t)(eq - name) : strlen(name);
        const cli_option_t *o = find(opts, n, name, len);
        if (!o) {
            char cut[128], shown[128];
            snprintf(cut, sizeof(cut), "%.*s", (int)len, name);
            snprintf(err, errlen, "unknown option '--%s' (see --help)", printable(cut, shown, sizeof(shown)));
            return -1;
        }
        const char *value;
        if (o->kind == CLI_FLAG) {
            if (eq) {
                snprintf(err, errlen, "--%s takes no value", o->name);
                return -1;
            }
            value = "";
        } else if (eq) {
            value = eq + 1;
        } else if (i + 1 < argc) {
            value = argv[++i];
        } else {
            snprintf(err, errlen, "--%s needs a value", o->name);
            return -1;
        }
        if (set_value(o, value, err, errlen) != 0)
            return -1;
        if (o->seen)
            *o->seen = 1;
    }
    return 0;
}

void cli_usage(FILE *out, const char *prog, const char *summary, const cli_option_t *opts, size_t n)
{
    fprintf(out, "usage: %s [options]\n%s\n\noptions:\n", prog, summary);
    for (size_t i = 0; i < n; i++) {
        char left[64];
        const char *arg = opts[i].kind == CLI_FLAG     ? ""
                          : opts[i].kind == CLI_CHOICE ? opts[i].choices
                          : opts[i].kind == CLI_STRING || opts[i].kind == CLI_LIST ? "STR"
                                                       : "N";
        snprintf(left, sizeof(left), "--%s%s%s", opts[i].name, *arg ? "=" : "", arg);
        fprintf(out, "  %-24s %s\n", left, opts[i].help);
    }
    fprintf(out, "  %-24s %s\n", "--help", "this text");
}
