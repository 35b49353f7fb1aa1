/*
 * fault_codes.h - the one registry of fault codes.  The same numbers appear
 * in the CAN protocol (the DBC's status frames), in summary.json under
 * "faults", in the trial log (tick_t.fault) and in docs/faults.md.
 * Never renumber; append new codes at the end.
 *
 * X(name, number, one-line meaning)
 */
#ifndef HYQ_FAULT_CODES_H
#define HYQ_FAULT_CODES_H

#define HYQ_FAULT_LIST(X)                                                              \
    X(NONE,            0, "no fault")                                                  \
    X(SENSOR_STALE,    1, "sensor data missing or stale beyond the watchdog limit")    \
    X(SENSOR_NONFINITE,2, "a sensor value is NaN or infinite")                         \
    X(NET_NONFINITE,   3, "the network output is NaN or infinite")                     \
    X(JOINT_LIMIT,     4, "a joint is outside its limits by more than the margin")     \
    X(FALL,            5, "trunk too low or tilted: the robot fell")                   \
    X(CMD_TIMEOUT,     6, "valve node: no valid command within its watchdog")          \
    X(BUS_OFF,         7, "CAN controller bus-off")                                    \
    X(FRAME_ERRORS,    8, "too many rejected frames (CRC, counter, length)")          \
    X(SIM_LOST,        9, "the simulator process stopped answering")                   \
    X(DEADLINE_OVERRUN,10, "a control tick overran its deadline")                      \
    X(FRAME_FLOOD,     11, "rejected frames (stale, replayed, forged) outnumber a message's genuine ones")

typedef enum {
#define HYQ_FAULT_ENUM(name, num, text) HYQ_FAULT_##name = num,
    HYQ_FAULT_LIST(HYQ_FAULT_ENUM)
#undef HYQ_FAULT_ENUM
} hyq_fault_t;

/* "SENSOR_STALE" for 1, ...; "UNKNOWN" for a number not in the registry. */
const char *hyq_fault_name(unsigned code);

#endif
