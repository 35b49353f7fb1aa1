/*
 * can_frame.h - one classic CAN frame, as it crosses every transport.
 * The id uses Linux's flag bits (struct can_frame), so the SocketCAN backend
 * copies it as it is and the protocol layer can reject what it cannot carry.
 */
#ifndef HYQ_CAN_FRAME_H
#define HYQ_CAN_FRAME_H

#include <stdint.h>

#define HYQ_CAN_EFF_FLAG 0x80000000u /* 29-bit extended id */
#define HYQ_CAN_RTR_FLAG 0x40000000u /* remote request */
#define HYQ_CAN_ERR_FLAG 0x20000000u /* error frame (from the controller) */
#define HYQ_CAN_SFF_MASK 0x000007FFu
#define HYQ_CAN_MAX_DLEN 8u

typedef struct {
    uint32_t id;                      /* 11-bit id | HYQ_CAN_*_FLAG */
    uint8_t len;                      /* 0..8 data bytes */
    uint8_t data[HYQ_CAN_MAX_DLEN];
} hyq_can_frame_t;

#endif
