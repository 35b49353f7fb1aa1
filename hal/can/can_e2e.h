/*
 * can_e2e.h - end-to-end protection of every bus frame (AUTOSAR E2E profile 2).
 *
 *   byte 0          CRC-8/AUTOSAR: poly 0x2F, init 0xFF, xorout 0xFF, not
 *                   reflected (check value over "123456789" = 0xDF), computed
 *                   over bytes 1..len-1 of the packed frame and then one data-ID
 *                   byte, DataIDList[counter] = (data_id + counter) mod 256.
 *   byte 1 bits 0-3 rolling counter 0..15, +1 per frame of that message.
 *
 * The CRC covers the packed wire bytes, never an in-memory struct.  Sender and
 * receiver (controller, simulator nodes) use this one file.  Firmware C.
 */
#ifndef HYQ_CAN_E2E_H
#define HYQ_CAN_E2E_H

#include <stddef.h>
#include <stdint.h>

#define HYQ_E2E_MIN_LEN 2u          /* CRC byte + counter byte */
#define HYQ_E2E_COUNTER_MOD 16u

/* CRC-8/AUTOSAR over data; `crc` is the running value (0xFF to start), the
 * result is NOT yet xor'ed with 0xFF (so it can be continued). */
uint8_t hyq_crc8_autosar_update(uint8_t crc, const uint8_t *data, size_t len);
/* The complete CRC-8/AUTOSAR of data (init 0xFF, xorout 0xFF). */
uint8_t hyq_crc8_autosar(const uint8_t *data, size_t len);

/* The profile-2 CRC of a packed frame: over payload[1..len-1] + data-ID byte. */
uint8_t hyq_e2e_crc(const uint8_t *payload, size_t len, uint8_t data_id);

/* Writes the counter into the low nibble of byte 1 and the CRC into byte 0.
 * len >= HYQ_E2E_MIN_LEN. */
void hyq_e2e_protect(uint8_t *payload, size_t len, uint8_t data_id, uint8_t counter);

/* Counter rule (tolerant, opendbc's leaky bucket; docs/reference/conventions.md §6):
 * every message keeps a bucket of wrong counters, +1 for each unexpected
 * counter, -1 for each expected one, clamped to [0, MAX_WRONG_COUNTERS].
 *   last + 1                      accepted (bucket - 1)
 *   last + 2 .. last + MAX_DELTA  accepted, delta - 1 frames counted lost, the
 *                                 reference moves (bucket + 1): one lost or
 *                                 corrupted frame costs that frame only
 *   last (the same again)         rejected as repeated: a duplicate (bucket + 1)
 *   anything else                 rejected as a stale replay (bucket + 1), the
 *                                 reference kept; two such frames in sequence
 *                                 (a long loss) re-synchronise, the second accepted
 * A frame that would be accepted while the bucket is full is rejected
 * (HYQ_E2E_COUNTER_ERRORS): the message is not trusted until in-sequence
 * frames have drained the bucket below the limit.  A bad CRC leaves the
 * state alone (the next good frame's jump counts it). */
#define HYQ_E2E_MAX_DELTA_COUNTER 7u   /* forward jumps up to this are losses, beyond: stale */
#define HYQ_E2E_MAX_WRONG_COUNTERS 5u  /* opendbc's MAX_WRONG_COUNTERS */

typedef enum {
    HYQ_E2E_OK = 0,           /* counter = last + 1 */
    HYQ_E2E_OK_INITIAL,       /* first frame of this message: counter taken as reference */
    HYQ_E2E_OK_SOME_LOST,     /* counter jumped forward within MAX_DELTA: accepted, *lost frames missing */
    HYQ_E2E_BAD_CRC,          /* not acted upon; the reference counter is kept */
    HYQ_E2E_REPEATED,         /* counter = last: a stale or duplicated frame */
    HYQ_E2E_WRONG_SEQUENCE,   /* counter out of the forward window (a stale replay) */
    HYQ_E2E_COUNTER_ERRORS,   /* would be accepted, but the wrong-counter bucket is full */
} hyq_e2e_status_t;

/* Receiver state of one message (caller-owned). */
typedef struct {
    uint8_t last_counter;
    uint8_t synced;           /* 0 until the first good frame */
    uint8_t candidate;        /* counter of the last out-of-window frame */
    uint8_t has_candidate;
    uint8_t wrong_counters;   /* the leaky bucket, 0..HYQ_E2E_MAX_WRONG_COUNTERS */
} hyq_e2e_rx_t;

/* Checks CRC and counter of a received frame.  Only HYQ_E2E_OK,
 * HYQ_E2E_OK_INITIAL and HYQ_E2E_OK_SOME_LOST may be acted upon.  *lost is
 * the number of frames missing before this one (else 0). */
hyq_e2e_status_t hyq_e2e_check(hyq_e2e_rx_t *rx, const uint8_t *payload, size_t len, uint8_t data_id,
                               uint8_t *lost);

#endif
