/* cli.c - the option tables' parser, --help and JSON echo (see cli.h). */
#include "cli.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const cli_option_t *find(const cli_option_t *opts, size_t n, const char *name, size_t len)
{
    for (size_t i = 0; i < n; i++)
        if (opts[i].name && strlen(opts[i].name) == len && strncmp(opts[i].name, name, len) == 0)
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

/* The n-th name of "a|b|c" into buf. */
static const char *choice_name(const char *choices, uint64_t idx, char *buf, size_t len)
{
    const char *p = choices;
    for (uint64_t i = 0; i < idx && p; i++) {
        p = strchr(p, '|');
        p = p ? p + 1 : NULL;
    }
    if (!p)
        return "?";
    const char *bar = strchr(p, '|');
    snprintf(buf, len, "%.*s", (int)(bar ? (size_t)(bar - p) : strlen(p)), p);
    return buf;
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

/* ---- the bound field, in its C type */

static double scale_of(const cli_option_t *o) { return o->scale != 0.0 ? o->scale : 1.0; }

static void int_set(const cli_field_t *f, uint64_t v)
{
    const uint8_t u8 = (uint8_t)v;
    const uint16_t u16 = (uint16_t)v;
    const uint32_t u32 = (uint32_t)v;
    const void *src = f->size == 1 ? (const void *)&u8 : f->size == 2 ? (const void *)&u16
                    : f->size == 4 ? (const void *)&u32 : (const void *)&v;
    memcpy(f->p, src, f->size);
}

static uint64_t int_get(const cli_field_t *f)
{
    uint8_t u8 = 0;
    uint16_t u16 = 0;
    uint32_t u32 = 0;
    uint64_t u64 = 0;
    void *dst = f->size == 1 ? (void *)&u8 : f->size == 2 ? (void *)&u16 : f->size == 4 ? (void *)&u32 : (void *)&u64;
    memcpy(dst, f->p, f->size);
    return f->size == 1 ? u8 : f->size == 2 ? u16 : f->size == 4 ? u32 : u64;
}

/* A number in the command line's unit into element k of the field. */
static void real_set(const cli_option_t *o, unsigned k, double v)
{
    const double x = v * scale_of(o);
    switch (o->field.type) {
    case CLI_T_F64: ((double *)o->field.p)[k] = x; break;
    case CLI_T_F32: ((float *)o->field.p)[k] = (float)x; break;
    case CLI_T_INT: int_set(&o->field, (uint64_t)lround(x)); break; /* seconds to ticks */
    default: break;
    }
}

/* Element k of the field in the command line's unit (a float field's value
 * as a float: what the program runs with). */
static double real_get(const cli_option_t *o, unsigned k)
{
    switch (o->field.type) {
    case CLI_T_F64: return ((const double *)o->field.p)[k] / scale_of(o);
    case CLI_T_F32: return (double)(float)((double)((const float *)o->field.p)[k] / scale_of(o));
    case CLI_T_INT: return (double)int_get(&o->field) / scale_of(o);
    default: return NAN;
    }
}

/* "x,y,z" of a vector field: each element in the fewest digits that give it back. */
static const char *vector_text(const cli_option_t *o, char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (unsigned k = 0; k < o->field.count && used < len; k++) {
        const float f = (float)real_get(o, k);
        char num[32];
        for (int digits = 1; digits <= 9; digits++) {
            snprintf(num, sizeof(num), "%.*g", digits, (double)f);
            if (strtof(num, NULL) == f)
                break;
        }
        const int w = snprintf(buf + used, len - used, "%s%s", k ? "," : "", num);
        used += w > 0 ? (size_t)w : 0;
    }
    return buf;
}

/* ---- parsing one value */

static int parse_real(const cli_option_t *o, const char *raw, const char *shown, double *out, char *err, size_t errlen)
{
    char *end = NULL;
    errno = 0;
    const double d = strtod(raw, &end);
    if (!*raw || *end || errno == ERANGE || !isfinite(d)) {
        snprintf(err, errlen, "--%s: '%s' is not a number", o->name, shown);
        return -1;
    }
    if (d < o->min || d > o->max) {
        snprintf(err, errlen, "--%s: %s is out of range [%g, %g]", o->name, shown, o->min, o->max);
        return -1;
    }
    *out = d;
    return 0;
}

static int set_count(const cli_option_t *o, const char *raw, const char *shown, char *err, size_t errlen)
{
    char *end = NULL;
    errno = 0;
    const unsigned long long u = (*raw && *raw != '-' && *raw != '+') ? strtoull(raw, &end, 10) : 0;
    if (!end || *end || errno == ERANGE) {
        snprintf(err, errlen, "--%s: '%s' is not a non-negative integer", o->name, shown);
        return -1;
    }
    if ((double)u < o->min || (double)u > o->max) {
        snprintf(err, errlen, "--%s: %s is out of range [%.0f, %.0f]", o->name, shown, o->min, o->max);
        return -1;
    }
    int_set(&o->field, (uint64_t)u);
    return 0;
}

/* "x,y,z": field.count numbers in range, one per element. */
static int set_vector(const cli_option_t *o, const char *raw, const char *shown, char *err, size_t errlen)
{
    double v[8];
    const char *p = raw;
    unsigned k = 0;
    for (; k < o->field.count && k < 8; k++) {
        char *end = NULL;
        v[k] = strtod(p, &end);
        if (end == p || !isfinite(v[k]) || v[k] < o->min || v[k] > o->max || *end != (k + 1 < o->field.count ? ',' : '\0'))
            break;
        p = end + 1;
    }
    if (k < o->field.count) {
        snprintf(err, errlen, "--%s: '%.40s' is not %u numbers separated by commas, each in [%g, %g]", o->name, shown,
                 o->field.count, o->min, o->max);
        return -1;
    }
    for (k = 0; k < o->field.count; k++)
        real_set(o, k, v[k]);
    return 0;
}

static int set_text(const cli_option_t *o, const char *raw, char *err, size_t errlen)
{
    if (o->kind == CLI_STRING && *raw) {
        *(const char **)o->field.p = raw;
        return 0;
    }
    cli_list_t *l = o->field.p;
    if (o->kind == CLI_LIST && *raw && l->n < CLI_LIST_MAX) {
        l->items[l->n++] = raw;
        return 0;
    }
    snprintf(err, errlen, !*raw ? "--%s: empty value" : "--%s: at most %d times", o->name, CLI_LIST_MAX);
    return -1;
}

static int set_value(const cli_option_t *o, const char *raw, char *err, size_t errlen)
{
    char shown[128];
    const char *v = printable(raw, shown, sizeof(shown));
    double d;
    int idx;
    switch (o->kind) {
    case CLI_FLAG:
        int_set(&o->field, 1);
        return 0;
    case CLI_REAL:
        if (parse_real(o, raw, v, &d, err, errlen) != 0)
            return -1;
        for (unsigned k = 0; k < o->field.count; k++)
            real_set(o, k, d);
        return 0;
    case CLI_COUNT:
        return set_count(o, raw, v, err, errlen);
    case CLI_CHOICE:
        if ((idx = choice_index(o->choices, raw)) < 0) {
            snprintf(err, errlen, "--%s: '%s' is not one of %s", o->name, v, o->choices);
            return -1;
        }
        int_set(&o->field, (uint64_t)idx);
        return 0;
    case CLI_VECTOR:
        return set_vector(o, raw, v, err, errlen);
    case CLI_STRING:
    case CLI_LIST:
        return set_text(o, raw, err, errlen);
    }
    return -1;
}

/* The value of argv[*i]'s option: after "=", the next argument, or none for a flag. */
static const char *option_value(const cli_option_t *o, const char *eq, int argc, char **argv, int *i, char *err,
                                size_t errlen)
{
    if (o->kind == CLI_FLAG) {
        if (eq)
            snprintf(err, errlen, "--%s takes no value", o->name);
        return eq ? NULL : "";
    }
    if (eq)
        return eq + 1;
    if (*i + 1 < argc)
        return argv[++*i];
    snprintf(err, errlen, "--%s needs a value", o->name);
    return NULL;
}

int cli_parse(int argc, char **argv, const cli_option_t *opts, size_t n, char *err, size_t errlen)
{
    for (int i = 1; i < argc; i++)
        if (strcmp(argv[i], "--help") == 0 || strcmp(argv[i], "-h") == 0)
            return 1;
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        char cut[128], shown[128];
        if (strncmp(a, "--", 2) != 0) {
            snprintf(err, errlen, "unexpected argument '%s' (options start with --)", printable(a, shown, sizeof(shown)));
            return -1;
        }
        const char *name = a + 2;
        const char *eq = strchr(name, '=');
        size_t len = eq ? (size_t)(eq - name) : strlen(name);
        const cli_option_t *o = find(opts, n, name, len);
        if (!o) {
            snprintf(cut, sizeof(cut), "%.*s", (int)len, name);
            snprintf(err, errlen, "unknown option '--%s' (see --help)", printable(cut, shown, sizeof(shown)));
            return -1;
        }
        const char *value = option_value(o, eq, argc, argv, &i, err, errlen);
        if (!value || set_value(o, value, err, errlen) != 0)
            return -1;
        if (o->seen)
            *o->seen = 1;
    }
    return 0;
}

/* ---- --help */

/* The option's current value as --help shows it; NULL: nothing to show. */
static const char *value_text(const cli_option_t *o, char *buf, size_t len)
{
    if (o->default_text)
        return o->default_text[0] ? o->default_text : NULL;
    switch (o->kind) {
    case CLI_REAL: snprintf(buf, len, "%g", real_get(o, 0)); return buf;
    case CLI_COUNT: snprintf(buf, len, "%llu", (unsigned long long)int_get(&o->field)); return buf;
    case CLI_CHOICE: return choice_name(o->choices, int_get(&o->field), buf, len);
    case CLI_VECTOR: return vector_text(o, buf, len);
    case CLI_STRING: return *(const char *const *)o->field.p;
    case CLI_FLAG:
    case CLI_LIST: return NULL;
    }
    return NULL;
}

static const char *arg_text(const cli_option_t *o)
{
    switch (o->kind) {
    case CLI_FLAG: return "";
    case CLI_CHOICE: return o->choices;
    case CLI_STRING:
    case CLI_LIST: return "STR";
    case CLI_VECTOR: return "N,N,N";
    case CLI_REAL:
    case CLI_COUNT: return "N";
    }
    return "";
}

void cli_usage(FILE *out, const char *prog, const char *summary, const cli_option_t *opts, size_t n)
{
    fprintf(out, "usage: %s [options]\n%s\n\noptions:\n", prog, summary);
    for (size_t i = 0; i < n; i++) {
        if (!opts[i].name) /* an echo of what the program derived: no option */
            continue;
        char left[64], val[96];
        const char *arg = arg_text(&opts[i]);
        snprintf(left, sizeof(left), "--%s%s%s", opts[i].name, *arg ? "=" : "", arg);
        const char *def = value_text(&opts[i], val, sizeof(val));
        fprintf(out, "  %-24s %s%s%s%s\n", left, opts[i].help, def ? " (default " : "", def ? def : "", def ? ")" : "");
    }
    fprintf(out, "  %-24s %s\n", "--help", "this text");
}

/* ---- the JSON echo */

static void echo_text(json_out_t *j, const cli_option_t *o)
{
    if (o->kind == CLI_LIST) {
        const cli_list_t *l = o->field.p;
        json_begin_array(j, o->json);
        for (int k = 0; k < l->n; k++)
            json_string(j, NULL, l->items[k]);
        json_end_array(j);
        return;
    }
    const char *v = *(const char *const *)o->field.p;
    if (o->json_given)
        json_bool(j, o->json_given, v != NULL);
    if (v)
        json_string(j, o->json, v);
    else if (!o->json_given)
        json_null(j, o->json);
}

static void echo_row(json_out_t *j, const cli_option_t *o)
{
    char buf[96];
    switch (o->kind) {
    case CLI_REAL: json_number(j, o->json, real_get(o, 0)); break;
    case CLI_COUNT: json_int(j, o->json, (long long)int_get(&o->field)); break;
    case CLI_CHOICE: json_string(j, o->json, choice_name(o->choices, int_get(&o->field), buf, sizeof(buf))); break;
    case CLI_FLAG: json_bool(j, o->json, int_get(&o->field) != 0); break;
    case CLI_VECTOR: json_string(j, o->json, vector_text(o, buf, sizeof(buf))); break;
    case CLI_STRING:
    case CLI_LIST: echo_text(j, o); break;
    }
}

static int echoed(const cli_option_t *o) { return o->echo != CLI_ECHO_NONE && o->json; }

static int same_group(const cli_option_t *a, const char *group) { return a->group && strcmp(a->group, group) == 0; }

void cli_echo_group(json_out_t *j, const cli_option_t *opts, size_t n, const char *group)
{
    json_begin_object(j, group);
    for (size_t i = 0; i < n; i++)
        if (echoed(&opts[i]) && same_group(&opts[i], group))
            echo_row(j, &opts[i]);
    json_end_object(j);
}

/* Whether a row of the same group comes before row i (its object is written already). */
static int group_written(const cli_option_t *opts, size_t i)
{
    for (size_t k = 0; k < i; k++)
        if (echoed(&opts[k]) && same_group(&opts[k], opts[i].group))
            return 1;
    return 0;
}

void cli_echo_json(json_out_t *j, const cli_option_t *opts, size_t n, cli_echo_t which)
{
    for (size_t i = 0; i < n; i++) {
        const cli_option_t *o = &opts[i];
        if (!echoed(o) || (which == CLI_ECHO_SUMMARY && (o->group || o->echo != CLI_ECHO_SUMMARY)))
            continue;
        if (!o->group)
            echo_row(j, o);
        else if (!group_written(opts, i))
            cli_echo_group(j, opts, n, o->group);
    }
}

/* ---- comparing runs (resuming a checkpoint) */

const uint32_t CLI_ACTS_NEVER = UINT32_MAX;

static int same_string(const char *a, const char *b) { return a == b || (a && b && strcmp(a, b) == 0); }

int cli_same_value(const cli_option_t *a, const cli_option_t *b)
{
    switch (a->field.type) {
    case CLI_T_STR: return same_string(*(const char *const *)a->field.p, *(const char *const *)b->field.p);
    case CLI_T_LIST: {
        const cli_list_t *la = a->field.p, *lb = b->field.p;
        if (la->n != lb->n)
            return 0;
        for (int k = 0; k < la->n; k++)
            if (!same_string(la->items[k], lb->items[k]))
                return 0;
        return 1;
    }
    default: return memcmp(a->field.p, b->field.p, (size_t)a->field.size * a->field.count) == 0;
    }
}

const cli_option_t *cli_row_of(const cli_option_t *opts, size_t n, const char *arg, int *value_follows)
{
    *value_follows = 0;
    if (strncmp(arg, "--", 2) != 0)
        return NULL;
    const char *name = arg + 2, *eq = strchr(name, '=');
    const cli_option_t *o = find(opts, n, name, eq ? (size_t)(eq - name) : strlen(name));
    *value_follows = o && o->kind != CLI_FLAG && !eq;
    return o;
}
