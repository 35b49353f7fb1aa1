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
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0)
            return 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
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

/* The n-th name of "a|b|c" into buf. */
static const char *choice_name(const char *choices, int idx, char *buf, size_t len)
{
    const char *p = choices;
    for (int i = 0; i < idx && p; i++) {
        p = strchr(p, '|');
        p = p ? p + 1 : NULL;
    }
    if (!p)
        return "?";
    const char *bar = strchr(p, '|');
    snprintf(buf, len, "%.*s", (int)(bar ? (size_t)(bar - p) : strlen(p)), p);
    return buf;
}

/* The option's current value as --help shows it; NULL: nothing to show. */
static const char *value_text(const cli_option_t *o, char *buf, size_t len)
{
    if (o->default_text)
        return o->default_text[0] ? o->default_text : NULL;
    switch (o->kind) {
    case CLI_DOUBLE: snprintf(buf, len, "%g", *(const double *)o->dest); return buf;
    case CLI_UINT: snprintf(buf, len, "%llu", (unsigned long long)*(const uint64_t *)o->dest); return buf;
    case CLI_CHOICE: return choice_name(o->choices, *(const int *)o->dest, buf, len);
    case CLI_STRING: return *(const char *const *)o->dest;
    case CLI_FLAG:
    case CLI_LIST: return NULL;
    }
    return NULL;
}

void cli_usage(FILE *out, const char *prog, const char *summary, const cli_option_t *opts, size_t n)
{
    fprintf(out, "usage: %s [options]\n%s\n\noptions:\n", prog, summary);
    for (size_t i = 0; i < n; i++) {
        char left[64], val[96];
        const char *arg = opts[i].kind == CLI_FLAG     ? ""
                          : opts[i].kind == CLI_CHOICE ? opts[i].choices
                          : opts[i].kind == CLI_STRING || opts[i].kind == CLI_LIST ? "STR"
                                                       : "N";
        snprintf(left, sizeof(left), "--%s%s%s", opts[i].name, *arg ? "=" : "", arg);
        const char *def = value_text(&opts[i], val, sizeof(val));
        fprintf(out, "  %-24s %s%s%s%s\n", left, opts[i].help, def ? " (default " : "", def ? def : "", def ? ")" : "");
    }
    fprintf(out, "  %-24s %s\n", "--help", "this text");
}

void cli_echo_json(json_out_t *j, const cli_option_t *opts, size_t n, int summary_only)
{
    for (size_t i = 0; i < n; i++) {
        const cli_option_t *o = &opts[i];
        if (!o->json || (summary_only && !o->summary))
            continue;
        char buf[96];
        switch (o->kind) {
        case CLI_DOUBLE: json_number(j, o->json, *(const double *)o->dest); break;
        case CLI_UINT: json_int(j, o->json, (long long)*(const uint64_t *)o->dest); break;
        case CLI_CHOICE: json_string(j, o->json, choice_name(o->choices, *(const int *)o->dest, buf, sizeof(buf))); break;
        case CLI_FLAG: json_bool(j, o->json, *(const int *)o->dest); break;
        case CLI_STRING: {
            const char *v = *(const char *const *)o->dest;
            if (v)
                json_string(j, o->json, v);
            else
                json_null(j, o->json);
            break;
        }
        case CLI_LIST: {
            const cli_list_t *l = o->dest;
            json_begin_array(j, o->json);
            for (int k = 0; k < l->n; k++)
                json_string(j, NULL, l->items[k]);
            json_end_array(j);
            break;
        }
        }
    }
}
