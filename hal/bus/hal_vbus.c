/*
 * hal_vbus.c - HAL backend "vbus": the CAN frames of hal/can/hyq.dbc over an
 * in-process virtual bus (can/can_vbus.h) to the ODE HyQ's bus nodes
 * (sim_bridge/bus/can_sim_nodes.c).  Every ordinary trial exercises the codec
 * and the E2E checks, deterministically, and gives bit for bit the trial a
 * two-process run over vcan gives.  ARGS: bus_config.c.
 */
#include "bus.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

/* One candump -L line: "(sec.usec) vbus ID#DATA" (CAN FD: "ID##FLAGS DATA",
 * FLAGS a hex digit, 1 = bit-rate switch), virtual time. */
void vbus_log_frame(hal_bus_t *b, const hyq_can_frame_t *f)
{
    if (!b->log)
        return;
    const uint64_t t = b->vbus->now_us;
    fprintf(b->log, "(%llu.%06llu) vbus %03X#", (unsigned long long)(t / 1000000u), (unsigned long long)(t % 1000000u),
            (unsigned)(f->id & HYQ_CAN_SFF_MASK));
    if (f->flags & HYQ_CAN_FLAG_FD)
        fprintf(b->log, "#%X", (f->flags & HYQ_CAN_FLAG_BRS) ? 1u : 0u);
    for (unsigned i = 0; i < f->len; i++)
        fprintf(b->log, "%02X", f->data[i]);
    fputc('\n', b->log);
}

/* The pump: the simulated nodes handle what the controller sent (a killed
 * simulator takes it and answers nothing). */
void vbus_pump(void *user)
{
    hal_bus_t *b = user;
    hyq_can_frame_t f, out[CAN_SIM_MAX_REPLY];
    uint64_t ts;
    b->sim_dead |= bus_faulting(b) && can_ff_sim_dead(&b->ff, b->tick); /* and stays dead, SHUTDOWN too */
    while (can_recv(&b->peer, &f, &ts) == CAN_RX_FRAME) {
        if (b->sim_dead)
            continue;
        const int n = can_sim_nodes_on_frame(&b->nodes, &f, out);
        for (int i = 0; i < n; i++)
            if (can_send(&b->peer, &out[i]) == 0)
                vbus_log_frame(b, &out[i]);
    }
}

static int vbus_open(hal_t *h, const char *args, const hal_config_t *hc)
{
    hal_bus_t *b = calloc(1, sizeof(*b));
    can_vbus_t *bus = calloc(1, sizeof(*bus));
    if (!b || !bus) {
        free(b);
        free(bus);
        snprintf(h->error, sizeof(h->error), "out of memory");
        return -ENOMEM;
    }
    int rc = bus_config_parse(&b->cfg, args, 0, hc, h->error, sizeof(h->error));
    if (rc == 0 && !b->cfg.world) {
        snprintf(h->error, sizeof(h->error), "--hal=vbus builds the simulated world: it needs the world's options");
        rc = -EINVAL;
    }
    if (rc == 0 && b->cfg.log_path[0] && !(b->log = fopen(b->cfg.log_path, "w"))) {
        snprintf(h->error, sizeof(h->error), "log=%s: %s", b->cfg.log_path, strerror(errno));
        rc = -EINVAL;
    }
    if (rc == 0 && b->cfg.inject_path[0])
        rc = bus_inject_load(b, h->error, sizeof(h->error));
    if (rc == 0)
        rc = can_sim_nodes_init(&b->nodes, b->cfg.world, h->error, sizeof(h->error));
    if (rc != 0) {
        if (b->log)
            fclose(b->log);
        free(b->injected);
        free(b);
        free(bus);
        return rc;
    }
    can_vbus_init(bus);
    can_vbus_attach(bus, 0, &b->tr);
    can_vbus_attach(bus, 1, &b->peer);
    bus->pump = vbus_pump;
    bus->pump_user = b;
    b->vbus = bus;
    return bus_open_common(h, b);
}

const hal_ops_t hal_vbus_ops = {
    HAL_BUS_OPS_FIELDS("vbus",
        "[stats=PATH,log=PATH,auth=KEYFILE,inject=PATH]: the ODE HyQ in this process behind the CAN frames (codec + "
        "E2E), deterministic",
        vbus_open),
    .checkpoint_save = bus_checkpoint_save,
    .checkpoint_restore = bus_checkpoint_restore,
};
