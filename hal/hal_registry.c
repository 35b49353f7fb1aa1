/*
 * hal_registry.c - the table of HAL backends and "--hal=NAME[:ARGS]" lookup.
 * A new backend adds one line to BACKENDS.
 */
#include "hal.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

extern const hal_ops_t hal_ode_ops;
extern const hal_ops_t hal_vbus_ops; /* bus/hal_vbus.c */
extern const hal_ops_t hal_can_ops;  /* bus/hal_can.c */

static const hal_ops_t *const BACKENDS[] = {
    &hal_ode_ops,
    &hal_vbus_ops,
    &hal_can_ops,
};
#define NUM_BACKENDS (sizeof(BACKENDS) / sizeof(BACKENDS[0]))

int hal_open(hal_t *h, const char *spec, const hal_config_t *cfg)
{
    memset(h, 0, sizeof(*h));
    const char *colon = strchr(spec, ':');
    size_t name_len = colon ? (size_t)(colon - spec) : strlen(spec);
    const char *args = colon ? colon + 1 : "";
    for (size_t i = 0; i < NUM_BACKENDS; i++) {
        if (strlen(BACKENDS[i]->name) == name_len && strncmp(BACKENDS[i]->name, spec, name_len) == 0) {
            h->ops = BACKENDS[i];
            int rc = h->ops->open(h, args, cfg);
            if (rc != 0)
                h->ops = NULL;
            return rc;
        }
    }
    char known[128] = "";
    for (size_t i = 0, used = 0; i < NUM_BACKENDS && used < sizeof(known); i++) {
        const int n = snprintf(known + used, sizeof(known) - used, "%s%s", i ? ", " : "", BACKENDS[i]->name);
        used += n > 0 ? (size_t)n : 0;
    }
    snprintf(h->error, sizeof(h->error), "unknown HAL backend '%.*s' (known: %s)", (int)name_len, spec, known);
    return -ENOENT;
}

void hal_close(hal_t *h)
{
    if (h->ops && h->ops->close)
        h->ops->close(h);
    h->ops = NULL;
}

void hal_backends_with(hal_op_t op, char *buf, size_t len)
{
    size_t used = 0;
    int found = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < NUM_BACKENDS && used < len; i++) {
        const hal_t probe = { .ops = BACKENDS[i] };
        if (!hal_supports(&probe, op))
            continue;
        const int n = snprintf(buf + used, len - used, "%s--hal=%s", found++ ? " or " : "", BACKENDS[i]->name);
        used += n > 0 ? (size_t)n : 0;
    }
}

void hal_list(char *buf, size_t len)
{
    size_t used = 0;
    buf[0] = '\0';
    for (size_t i = 0; i < NUM_BACKENDS && used < len; i++) {
        int n = snprintf(buf + used, len - used, "  %-10s %s\n", BACKENDS[i]->name, BACKENDS[i]->help);
        if (n < 0)
            break;
        used += (size_t)n;
    }
}

static int no_checkpoint(hal_t *h)
{
    snprintf(h->error, sizeof(h->error), "--hal=%s cannot be checkpointed (the backends that can: ode, vbus)",
             h->ops->name);
    return -ENOTSUP;
}

long hal_checkpoint_save(hal_t *h, uint8_t *buf, size_t len)
{
    return h->ops->checkpoint_save ? h->ops->checkpoint_save(h, buf, len) : no_checkpoint(h);
}

int hal_checkpoint_restore(hal_t *h, const uint8_t *buf, size_t len)
{
    return h->ops->checkpoint_restore ? h->ops->checkpoint_restore(h, buf, len) : no_checkpoint(h);
}
