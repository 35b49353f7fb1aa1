/*
 * bus_checkpoint.c - the vbus backend's complete state between two ticks as
 * checkpoint sections (hal.h: checkpoint_save / checkpoint_restore;
 * docs/checkpoints.md): the simulator behind the nodes, then one section of
 * everything the backend keeps from tick to tick -- hal_bus_t (both ends'
 * E2E windows and counters, the 32-bit tick, the session's nonces, the
 * replay, flood, spoof and plausibility detectors, the bus-state records,
 * the degraded-operation state, the attacker's place in inject=PATH), the
 * nodes (can_sim_nodes_t: clock, ARM and end rules, heartbeats, the
 * session) and the frames on the virtual bus.
 *
 * Whole images, not a list of fields: a field added to any of these structs
 * is carried without a change here, which a list would silently miss.  The
 * checkpoint carries the build's identity (ckpt: a file of another build is
 * refused), so the image's layout is this program's.  What belongs to the
 * process rather than the trial stays the resuming process's own: the
 * configuration, transports, file, key objects and the simulator pointer
 * (scrub/keep_process below).  The health record's names (hal_health_t:
 * reported_by, a bus state's name and source) point at this program's
 * string constants: they travel as text and come back as the very same
 * constants (names_out/names_in).  A new pointer member of these structs
 * needs its line in scrub and keep_process, or such a translation.  --bus-auth: the resumed process made its own
 * session at open; the checkpoint's nonces then re-derive the checkpoint's
 * session key on both ends, so the frames on the bus (sealed with it) check.
 * inject=PATH's frames are read again from the file, and refused if they
 * differ from the checkpoint's (a digest).  Not carried, so refused: --fault's frame faults (with --fault itself,
 * options.c), the can backend (a real bus has no image).
 */
#include "bus.h"

#include <errno.h>
#include <string.h>

#include "hal_checkpoint.h"

#define NAME_LEN 16   /* the longest of the names below, with its NUL */

typedef struct {
    hal_bus_t bus;                  /* the nodes inside */
    can_vbus_queue_t to[2];         /* the frames on the bus */
    uint64_t now_us;
    /* the health record's names ("": NULL) */
    char fault_by[HAL_HEALTH_MAX_FAULTS][NAME_LEN];
    char state_name[HAL_HEALTH_MAX_BUS_STATES][NAME_LEN], state_source[HAL_HEALTH_MAX_BUS_STATES][NAME_LEN];
    uint8_t injected_sha[CKPT_DIGEST_LEN]; /* inject=PATH's frames as read: the file may change */
} vbus_state_t;

/* SHA-256 of the attacker's frames (inject=PATH), field by field. */
static void injected_digest(const hal_bus_t *b, uint8_t digest[CKPT_DIGEST_LEN])
{
    ckpt_io_t io;
    memset(digest, 0, CKPT_DIGEST_LEN);
    if (ckpt_io_hash_begin(&io) != 0)
        return;
    for (size_t i = 0; i < b->n_injected; i++) {
        bus_injected_t e = b->injected[i];
        ckpt_io_u32(&io, &e.tick, 1);
        ckpt_io_u8(&io, &e.before_sync, 1);
        ckpt_io_u32(&io, &e.f.id, 1);
        ckpt_io_u8(&io, &e.f.len, 1);
        ckpt_io_u8(&io, &e.f.flags, 1);
        ckpt_io_u8(&io, e.f.data, e.f.len <= sizeof(e.f.data) ? e.f.len : sizeof(e.f.data));
    }
    ckpt_io_hash_end(&io, digest);
}

static void name_out(char out[NAME_LEN], const char **p)
{
    snprintf(out, NAME_LEN, "%s", *p ? *p : "");
    *p = NULL;
}

/* The constant a saved name stands for (NULL for ""): 0, or -1 if none does (a damaged section). */
static int name_in(const char in[NAME_LEN], const char **p)
{
    *p = NULL;
    if (!in[0])
        return 0;
    for (unsigned node = 0; bus_node_name(node); node++)
        if (!strcmp(in, bus_node_name(node)))
            return *p = bus_node_name(node), 0;
    for (int s = CAN_BUS_ERROR_ACTIVE; s <= CAN_BUS_STOPPED; s++)
        if (!strcmp(in, can_bus_state_name((can_bus_state_t)s)))
            return *p = can_bus_state_name((can_bus_state_t)s), 0;
    if (!strcmp(in, "controller"))
        return *p = "controller", 0;
    return -1;
}

static void names_out(vbus_state_t *v)
{
    hal_health_t *hl = &v->bus.faults;
    for (int i = 0; i < HAL_HEALTH_MAX_FAULTS; i++)
        name_out(v->fault_by[i], &hl->faults[i].reported_by);
    for (int i = 0; i < HAL_HEALTH_MAX_BUS_STATES; i++) {
        name_out(v->state_name[i], &hl->bus_states[i].state);
        name_out(v->state_source[i], &hl->bus_states[i].source);
    }
    for (int i = 0; i < HAL_HEALTH_MAX_RX; i++)
        hl->rx[i].name = NULL;   /* not used in the bus's own record */
}

static int names_in(vbus_state_t *v)
{
    hal_health_t *hl = &v->bus.faults;
    int rc = 0;
    for (int i = 0; i < HAL_HEALTH_MAX_FAULTS; i++)
        rc |= name_in(v->fault_by[i], &hl->faults[i].reported_by);
    for (int i = 0; i < HAL_HEALTH_MAX_BUS_STATES; i++) {
        rc |= name_in(v->state_name[i], &hl->bus_states[i].state);
        rc |= name_in(v->state_source[i], &hl->bus_states[i].source);
    }
    return rc;
}

static void vbus_state_io(ckpt_io_t *io, void *state)
{
    ckpt_io_u8(io, (uint8_t *)state, sizeof(vbus_state_t));
}

/* The image without this process's pointers and configuration (zeroed: no address in a file). */
static void scrub(hal_bus_t *img)
{
    memset(&img->cfg, 0, sizeof(img->cfg));
    img->tr.ops = img->peer.ops = NULL;
    img->tr.priv = img->peer.priv = NULL;
    img->log = NULL;
    img->vbus = NULL;
    img->nodes.sim = NULL;
    img->auth = img->nodes_auth = NULL;
    img->injected = NULL;
    img->ep.auth = img->nodes.ep.auth = NULL;
}

/* Into the restored image, what stays the resuming process's. */
static void keep_process(hal_bus_t *img, const hal_bus_t *live)
{
    img->cfg = live->cfg;
    const can_health_t tr_health = img->tr.health, peer_health = img->peer.health;
    img->tr = live->tr;
    img->peer = live->peer;
    img->tr.health = tr_health;
    img->peer.health = peer_health;
    img->log = live->log;
    img->vbus = live->vbus;
    img->nodes.sim = live->nodes.sim;
    img->auth = live->auth;
    img->nodes_auth = live->nodes_auth;
    img->injected = live->injected;
    img->n_injected = live->n_injected;
    img->ep.auth = live->ep.auth;
    img->nodes.ep.auth = live->nodes.ep.auth;
}

/* The checkpoint's session key into an end's MAC (its nonces came with the
 * image).  hyq_can_answer_session is the protocol layer's door to the
 * derivation; it runs on a scratch copy, so no counter moves.  0 or -1. */
static int rekey(const hyq_can_endpoint_t *ep)
{
    if (!ep->auth || !ep->session)
        return 0;
    hyq_can_endpoint_t scratch = *ep;
    hyq_can_frame_t unused;
    return hyq_can_answer_session(&scratch, ep->nonce[0], ep->nonce[1], &unused);
}

static int not_carried(hal_t *h, const hal_bus_t *b)
{
    if (!b->vbus) {
        snprintf(h->error, sizeof(h->error), "--hal=%s cannot be checkpointed (only vbus carries its bus)",
                 h->ops->name);
        return -ENOTSUP;
    }
    if (b->ff.any) {
        snprintf(h->error, sizeof(h->error), "--hal=vbus cannot be checkpointed with injected bus faults (--fault)");
        return -ENOTSUP;
    }
    return 0;
}

long bus_checkpoint_save(hal_t *h, uint8_t *buf, size_t len)
{
    hal_bus_t *b = h->priv;
    if (not_carried(h, b) != 0)
        return -ENOTSUP;
    static vbus_state_t v;   /* large (the bus's queues): static, the program is one trial */
    memset(&v, 0, sizeof(v));
    memcpy(&v.bus, b, sizeof(v.bus));
    scrub(&v.bus);
    names_out(&v);
    injected_digest(b, v.injected_sha);
    memcpy(v.to, b->vbus->to, sizeof(v.to));
    v.now_us = b->vbus->now_us;
    return hal_sim_checkpoint_save(h, b->nodes.sim, vbus_state_io, &v, buf, len);
}

int bus_checkpoint_restore(hal_t *h, const uint8_t *buf, size_t len)
{
    hal_bus_t *b = h->priv;
    if (not_carried(h, b) != 0)
        return -ENOTSUP;
    static vbus_state_t v;   /* read into a copy: the backend stays as it is if refused */
    if (hal_sim_checkpoint_restore(h, b->nodes.sim, vbus_state_io, &v, buf, len) != 0)
        return -EINVAL;
    keep_process(&v.bus, b);
    uint8_t injected_sha[CKPT_DIGEST_LEN];
    injected_digest(b, injected_sha);
    if (memcmp(injected_sha, v.injected_sha, sizeof(injected_sha)) != 0) {
        snprintf(h->error, sizeof(h->error), "--hal=vbus checkpoint: inject=PATH's frames differ from those it was "
                 "made with (the file changed)");
        return -EINVAL;
    }
    if (names_in(&v) != 0) {
        snprintf(h->error, sizeof(h->error), "--hal=vbus checkpoint: a name in its health record is none of this "
                 "program's (damaged)");
        return -EINVAL;
    }
    if ((b->auth != NULL) != (v.bus.ep.session != 0)) {
        snprintf(h->error, sizeof(h->error), "--hal=vbus checkpoint: its bus was %s, this one is %s",
                 v.bus.ep.session ? "authenticated" : "plain", b->auth ? "authenticated" : "plain");
        return -EINVAL;
    }
    if (rekey(&v.bus.ep) != 0 || rekey(&v.bus.nodes.ep) != 0) {
        snprintf(h->error, sizeof(h->error), "--hal=vbus checkpoint: its session key cannot be derived");
        return -EINVAL;
    }
    memcpy(b, &v.bus, sizeof(*b));
    memcpy(b->vbus->to, v.to, sizeof(v.to));
    b->vbus->now_us = v.now_us;
    return 0;
}
