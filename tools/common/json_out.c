#include "json_out.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>

static void put(json_out_t *j, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(j->buf + j->len, j->cap - j->len, fmt, ap);
    va_end(ap);
    if (n < 0 || (size_t)n >= j->cap - j->len) {
        j->overflow = 1;
        j->len = j->cap - 1;
    } else {
        j->len += (size_t)n;
    }
}

static void put_string(json_out_t *j, const char *s)
{
    put(j, "\"");
    for (; *s; s++) {
        if (*s == '"' || *s == '\\')
            put(j, "\\%c", *s);
        else if ((unsigned char)*s < 0x20)
            put(j, "\\u%04x", (unsigned char)*s);
        else
            put(j, "%c", *s);
    }
    put(j, "\"");
}

static void key(json_out_t *j, const char *k)
{
    if (j->need_comma[j->depth])
        put(j, j->one_line ? ", " : ",");
    j->need_comma[j->depth] = 1;
    if (!j->one_line)
        put(j, "\n%*s", 2 * j->depth, "");
    if (k) {
        put_string(j, k);
        put(j, ": ");
    }
}

void json_init(json_out_t *j, char *buf, size_t cap)
{
    j->buf = buf;
    j->cap = cap;
    j->len = 0;
    j->depth = 0;
    j->overflow = 0;
    j->one_line = 0;
    for (int i = 0; i < 16; i++)
        j->need_comma[i] = 0;
    buf[0] = '\0';
}

static void open_(json_out_t *j, const char *k, const char *brace)
{
    if (j->depth > 0 || j->len > 0)
        key(j, k);
    put(j, "%s", brace);
    if (j->depth < 15)
        j->depth++;
    j->need_comma[j->depth] = 0;
}

static void close_(json_out_t *j, const char *brace)
{
    j->depth--;
    if (j->one_line)
        put(j, "%s", brace);
    else
        put(j, "\n%*s%s", 2 * j->depth, "", brace);
}

void json_init_line(json_out_t *j, char *buf, size_t cap)
{
    json_init(j, buf, cap);
    j->one_line = 1;
}

void json_begin_object(json_out_t *j, const char *k) { open_(j, k, "{"); }
void json_end_object(json_out_t *j) { close_(j, "}"); }
void json_begin_array(json_out_t *j, const char *k) { open_(j, k, "["); }
void json_end_array(json_out_t *j) { close_(j, "]"); }

void json_number(json_out_t *j, const char *k, double v)
{
    key(j, k);
    if (isfinite(v))
        put(j, "%.9g", v);
    else
        put(j, "null");
}

void json_int(json_out_t *j, const char *k, long long v)
{
    key(j, k);
    put(j, "%lld", v);
}

void json_bool(json_out_t *j, const char *k, int v)
{
    key(j, k);
    put(j, v ? "true" : "false");
}

void json_string(json_out_t *j, const char *k, const char *v)
{
    key(j, k);
    put_string(j, v);
}

void json_null(json_out_t *j, const char *k)
{
    key(j, k);
    put(j, "null");
}
