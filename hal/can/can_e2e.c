/*
 * can_e2e.c - CRC-8/AUTOSAR and the profile-2 counter check (see can_e2e.h).
 * Bitwise CRC: 8 shifts per byte is ~100 ns for a frame on a PC and a few us
 * on a Cortex-M4F, cheaper than the 256-byte table in flash is worth.
 */
#include "can_e2e.h"

#define CRC8_AUTOSAR_POLY 0x2Fu

uint8_t hyq_crc8_autosar_update(uint8_t crc, const uint8_t *data, size_t len)
{
    for (size_t i = 0; i < len; i++) {
        crc ^= data[i];
        for (int b = 0; b < 8; b++)
            crc = (uint8_t)((crc & 0x80u) ? (uint8_t)(crc << 1) ^ CRC8_AUTOSAR_POLY : (uint8_t)(crc << 1));
    }
    return crc;
}

uint8_t hyq_crc8_autosar(const uint8_t *data, size_t len)
{
    return (uint8_t)(hyq_crc8_autosar_update(0xFFu, data, len) ^ 0xFFu);
}

uint8_t hyq_e2e_crc(const uint8_t *payload, size_t len, uint8_t data_id)
{
    const uint8_t counter = payload[1] & 0x0Fu;
    const uint8_t id = (uint8_t)(data_id + counter); /* DataIDList[counter] */
    uint8_t crc = hyq_crc8_autosar_update(0xFFu, payload + 1, len - 1u);
    crc = hyq_crc8_autosar_update(crc, &id, 1u);
    return (uint8_t)(crc ^ 0xFFu);
}

void hyq_e2e_protect(uint8_t *payload, size_t len, uint8_t data_id, uint8_t counter)
{
    payload[1] = (uint8_t)((payload[1] & 0xF0u) | (counter & 0x0Fu));
    payload[0] = hyq_e2e_crc(payload, len, data_id);
}

static void bucket_up(hyq_e2e_rx_t *rx)
{
    if (rx->wrong_counters < HYQ_E2E_MAX_WRONG_COUNTERS)
        rx->wrong_counters++;
}

/* An acceptable frame is still refused while the bucket is full. */
static hyq_e2e_status_t trusted(const hyq_e2e_rx_t *rx, hyq_e2e_status_t ok)
{
    return rx->wrong_counters >= HYQ_E2E_MAX_WRONG_COUNTERS ? HYQ_E2E_COUNTER_ERRORS : ok;
}

hyq_e2e_status_t hyq_e2e_check(hyq_e2e_rx_t *rx, const uint8_t *payload, size_t len, uint8_t data_id,
                               uint8_t *lost)
{
    *lost = 0;
    if (len < HYQ_E2E_MIN_LEN || hyq_e2e_crc(payload, len, data_id) != payload[0])
        return HYQ_E2E_BAD_CRC;
    const uint8_t counter = payload[1] & 0x0Fu;
    if (!rx->synced) {
        rx->synced = 1;
        rx->last_counter = counter;
        return HYQ_E2E_OK_INITIAL;
    }
    const uint8_t delta = (uint8_t)((counter - rx->last_counter) & 0x0Fu);
    if (delta == 0u) {
        bucket_up(rx);
        return HYQ_E2E_REPEATED;
    }
    if (delta == 1u) {
        rx->last_counter = counter;
        rx->has_candidate = 0;
        if (rx->wrong_counters > 0u)
            rx->wrong_counters--;
        return trusted(rx, HYQ_E2E_OK);
    }
    if (delta <= HYQ_E2E_MAX_DELTA_COUNTER) {
        rx->last_counter = counter; /* frames were lost: the sequence goes on from here */
        rx->has_candidate = 0;
        bucket_up(rx);
        *lost = (uint8_t)(delta - 1u);
        return trusted(rx, HYQ_E2E_OK_SOME_LOST);
    }
    bucket_up(rx); /* out of the window: the reference is kept */
    if (rx->has_candidate && counter == ((rx->candidate + 1u) & 0x0Fu)) {
        rx->last_counter = counter; /* a new sequence after a long loss */
        rx->has_candidate = 0;
        return trusted(rx, HYQ_E2E_OK_SOME_LOST);
    }
    rx->candidate = counter;
    rx->has_candidate = 1;
    return HYQ_E2E_WRONG_SEQUENCE;
}
