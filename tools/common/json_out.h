/* json_out.h - append-only JSON writer into a fixed buffer (host side). */
#ifndef HYQ_JSON_OUT_H
#define HYQ_JSON_OUT_H

#include <stddef.h>

typedef struct {
    char *buf;
    size_t len, cap;
    int need_comma[16];
    int depth;
    int overflow;
} json_out_t;

void json_init(json_out_t *j, char *buf, size_t cap);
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
