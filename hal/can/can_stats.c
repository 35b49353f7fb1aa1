/* can_stats.c - an end's bus counters as JSON members (see can_stats.h). */
#include "can_stats.h"

void can_stats_json(json_out_t *j, const hyq_can_rx_stats_t *rx, const can_health_t *tr)
{
    json_int(j, "tx_frames", (long long)tr->tx_frames);
    json_int(j, "rx_frames", (long long)tr->rx_frames);
    json_int(j, "tx_full", (long long)tr->tx_full);
    json_int(j, "rx_overflow", (long long)tr->rx_overflow);
    json_int(j, "error_frames", (long long)tr->rx_error_frames);
    json_string(j, "bus_state", can_bus_state_name(tr->state));
    json_int(j, "accepted", rx->accepted);
    json_int(j, "rejected", hyq_can_rejected(rx));
    json_int(j, "unknown_id", rx->unknown_id);
    json_int(j, "bad_length", rx->bad_length);
    json_int(j, "bad_crc", rx->bad_crc);
    json_int(j, "repeated", rx->repeated);
    json_int(j, "wrong_sequence", rx->wrong_sequence);
    json_int(j, "counter_errors", rx->counter_errors);
    json_int(j, "lost", rx->lost);
}
