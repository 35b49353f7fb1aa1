/*
 * json_out.h - the project's one JSON writer: append-only, into a fixed
 * buffer, no allocation (host side).  Indented (summary.json, the options
 * record) or on one line (json_init_line: the bus statistics files and their
 * report on stderr).  It depends on nothing but stdio, so the HAL's bus
 * backend uses it as well as the programs.
 */
#ifndef HYQ_JSON_OUT_H
#define HYQ_JSON_OUT_H

#include <stddef.h>

typedef struct {
    char *buf;
    size_t len, cap;
    int need_comma[16];
    int depth;
    int overflow;
    int one_line;            /* {"a": 1, "b": 2} instead of one member per line */
} json_out_t;

void json_init(json_out_t *j, char *buf, size_t cap);
void json_init_line(json_out_t *j, char *buf, size_t cap);
void json_begin_object(json_out_t *j, const char *key);   /* key NULL at top level / in arrays */
void json_end_object(json_out_t *j);
void json_begin_array(json_out_t *j, const char *key);
void json_end_array(json_out_t *j);
void json_number(json_out_t *j, const char *key, double v);   /* NaN/Inf -> null */
void json_int(json_out_t *j, const char *key, long long v);
void json_bool(json_out_t *j, const char *key, int v);
void json_string(json_out_t *j, const char *key, const char *v);
void json_null(json_out_t *j, const char *key);

#endif
