/* hal_checkpoint.c - the simulator-backed backends' checkpoint sections (see hal_checkpoint.h). */
#include "hal_checkpoint.h"

#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "sim_checkpoint.h"

static void own_identity(const hal_t *h, uint8_t digest[CKPT_DIGEST_LEN])
{
    ckpt_sha256(h->ops->name, strlen(h->ops->name), digest);
}

long hal_sim_checkpoint_save(hal_t *h, const hyq_sim_t *sim, ckpt_visit_t visit, void *state, uint8_t *buf,
                             size_t len)
{
    uint8_t id[CKPT_DIGEST_LEN];
    own_identity(h, id);
    const size_t sim_len = hyq_sim_checkpoint_size(sim);
    const size_t own_len = ckpt_save_visit(NULL, 0, CKPT_KIND_HAL, id, visit, state);
    if (!buf)
        return (long)(sim_len + own_len);
    if (len < sim_len + own_len) {
        snprintf(h->error, sizeof(h->error), "--hal=%s checkpoint: %zu bytes of room, %zu needed", h->ops->name, len,
                 sim_len + own_len);
        return -ENOSPC;
    }
    if (hyq_sim_checkpoint_save(sim, buf, sim_len, h->error, sizeof(h->error)) != 0)
        return -EINVAL;
    ckpt_save_visit(buf + sim_len, own_len, CKPT_KIND_HAL, id, visit, state);
    return (long)(sim_len + own_len);
}

int hal_sim_checkpoint_restore(hal_t *h, hyq_sim_t *sim, ckpt_visit_t visit, void *state, const uint8_t *buf,
                               size_t len)
{
    uint8_t id[CKPT_DIGEST_LEN];
    own_identity(h, id);
    const size_t sim_len = ckpt_section_len_at(buf, len);
    if (sim_len == 0 || sim_len > len) {
        snprintf(h->error, sizeof(h->error), "--hal=%s checkpoint truncated or not one (%zu bytes)", h->ops->name, len);
        return -EINVAL;
    }
    if (ckpt_restore_visit(buf + sim_len, len - sim_len, CKPT_KIND_HAL, id, visit, state, h->error,
                           sizeof(h->error)) != 0 ||
        hyq_sim_checkpoint_restore(sim, buf, sim_len, h->error, sizeof(h->error)) != 0)
        return -EINVAL;
    return 0;
}
