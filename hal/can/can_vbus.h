/*
 * can_vbus.h - an in-process virtual CAN bus between two ends, A and B:
 * two fixed-size FIFO queues, no threads, no clock reads, so a trial over it
 * is deterministic.  A frame sent by one end is delivered, in order, to the
 * other (a real bus delivers to every other node too; there are only two
 * here).  When end A finds its queue empty it calls the optional pump hook, which
 * lets end B (the simulated nodes) run and answer.
 */
#ifndef HYQ_CAN_VBUS_H
#define HYQ_CAN_VBUS_H

#include "can_transport.h"

#define CAN_VBUS_DEPTH 128u           /* frames per direction; a tick needs ~20 */

typedef struct {
    hyq_can_frame_t q[CAN_VBUS_DEPTH];
    uint32_t head, count;
} can_vbus_queue_t;

typedef struct can_vbus can_vbus_t;
typedef struct {
    can_vbus_t *bus;
    int side;
} can_vbus_end_t;

struct can_vbus {
    can_vbus_queue_t to[2];            /* to[0]: frames for end A, to[1]: for end B */
    uint64_t now_us;                   /* virtual receive time stamp, set by the owner */
    void (*pump)(void *user);          /* called when end A would find nothing to read */
    void *pump_user;
    can_vbus_end_t ends[2];            /* what each end's transport points at */
};

void can_vbus_init(can_vbus_t *bus);
/* Makes t the end `side` (0 = A, 1 = B) of the bus. */
void can_vbus_attach(can_vbus_t *bus, int side, can_transport_t *t);

#endif
