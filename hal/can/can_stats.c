/* can_stats.c - an end's bus counters as JSON members (see can_stats.h). */
#include "can_stats.h"

void can_stats_rx_json(json_out_t *j, const hyq_can_rx_stats_t *rx)
{
    for (unsigned k = 0; k < HYQ_CAN_NUM_STAT_KINDS; k++)
        json_int(j, hyq_can_stat_name(k), (long long)hyq_can_stat(rx, k));
    json_int(j, "rejected", (long long)hyq_can_rejected(rx));
}

void can_stats_json(json_out_t *j, const hyq_can_rx_stats_t *rx, const can_health_t *tr)
{
    json_int(j, "tx_frames", (long long)tr->tx_frames);
    json_int(j, "rx_frames", (long long)tr->rx_frames);
    json_int(j, "tx_full", (long long)tr->tx_full);
    json_int(j, "rx_overflow", (long long)tr->rx_overflow);
    json_int(j, "error_frames", (long long)tr->rx_error_frames);
    json_string(j, "bus_state", can_bus_state_name(tr->state));
    can_stats_rx_json(j, rx);
}
