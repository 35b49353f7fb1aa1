/*
 * can_stats.h - one end's bus counters as JSON members: the transport's
 * health and the receive checks' counts, one per StatKind of the DBC.  The
 * one writer of the block both ends report (the bus backends' stats=PATH,
 * ./hyq_sim --stats=PATH).
 */
#ifndef HYQ_CAN_STATS_H
#define HYQ_CAN_STATS_H

#include "can_transport.h"
#include "hyq_can_map.h"
#include "json_out.h"

/* `"accepted": N, "unknown_id": N, ..., "rejected": N`: one member per StatKind. */
void can_stats_rx_json(json_out_t *j, const hyq_can_rx_stats_t *rx);
/* The transport's health, then can_stats_rx_json(). */
void can_stats_json(json_out_t *j, const hyq_can_rx_stats_t *rx, const can_health_t *tr);

#endif
