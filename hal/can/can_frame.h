/*
 * can_frame.h - one CAN frame, classic or CAN FD, as it crosses every
 * transport.  The id uses Linux's flag bits (struct can_frame), so the
 * SocketCAN backend copies it as it is and the protocol layer can reject
 * what it cannot carry.  Classic frames carry 0..8 data bytes; CAN FD frames
 * 0..8, 12, 16, 20, 24, 32, 48 or 64 (the authenticated frames of
 * --bus-auth, docs/can_protocol.md).
 */
#ifndef HYQ_CAN_FRAME_H
#define HYQ_CAN_FRAME_H

#include <stdint.h>

#define HYQ_CAN_EFF_FLAG 0x80000000u /* 29-bit extended id */
#define HYQ_CAN_RTR_FLAG 0x40000000u /* remote request */
#define HYQ_CAN_ERR_FLAG 0x20000000u /* error frame (from the controller) */
#define HYQ_CAN_SFF_MASK 0x000007FFu
#define HYQ_CAN_MAX_DLEN 8u          /* classic */
#define HYQ_CANFD_MAX_DLEN 64u

#define HYQ_CAN_FLAG_FD  0x01u       /* a CAN FD frame (FDF) */
#define HYQ_CAN_FLAG_BRS 0x02u       /* FD: the data phase at the higher bit rate */

typedef struct {
    uint32_t id;                      /* 11-bit id | HYQ_CAN_*_FLAG */
    uint8_t len;                      /* data bytes */
    uint8_t flags;                    /* HYQ_CAN_FLAG_* */
    uint8_t data[HYQ_CANFD_MAX_DLEN];
} hyq_can_frame_t;

/* A length a CAN FD frame can have (0..8, 12, 16, 20, 24, 32, 48, 64). */
static inline int hyq_canfd_len_ok(unsigned len)
{
    return len <= 8u || len == 12u || len == 16u || len == 20u || len == 24u || len == 32u || len == 48u ||
           len == 64u;
}

#endif
