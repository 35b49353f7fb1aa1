/* libFuzzer target: decoding of the trial log / telemetry record (lcm-gen's
 * hyq_tick_t).  Decode must reject what is not a tick and round-trip what is. */
#include <stdint.h>
#include <string.h>

#include "hyq_tick_t.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    hyq_tick_t msg;
    int n = hyq_tick_t_decode(data, 0, (int)size, &msg);
    if (n < 0)
        return 0;
    static uint8_t again[4096];
    int len = hyq_tick_t_encoded_size(&msg);
    if (len != n || len > (int)sizeof(again))
        __builtin_trap();
    if (hyq_tick_t_encode(again, 0, len, &msg) != len)
        __builtin_trap();
    /* NaN payloads re-encode to the same bits, so the bytes must match exactly */
    if (memcmp(again, data, (size_t)len) != 0)
        __builtin_trap();
    hyq_tick_t_decode_cleanup(&msg);
    return 0;
}
