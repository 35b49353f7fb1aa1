/*
 * standing_pose.h - the SRDF "standing" posture of HyQ (reference/hyq-model.md
 * section 6: SRDF "standing", yarf, go0, impedance-controller "home").
 * The nominal foot positions of the trot generator and the trunk controller's
 * standing height are computed from this pose by forward kinematics.
 */
#ifndef HYQ_STANDING_POSE_H
#define HYQ_STANDING_POSE_H

#include "hyq_types.h"

#define HYQ_STAND_HAA        (-0.2f)   /* all legs: slightly abducted */
#define HYQ_STAND_HFE_FRONT  ( 0.75f)
#define HYQ_STAND_HFE_HIND   (-0.75f)
#define HYQ_STAND_KFE_FRONT  (-1.5f)   /* front knees point backward */
#define HYQ_STAND_KFE_HIND   ( 1.5f)   /* hind knees point forward */

/* All 12 joints, order LF, RF, LH, RH x HAA, HFE, KFE. */
#define HYQ_STANDING_POSE_INIT { \
    HYQ_STAND_HAA, HYQ_STAND_HFE_FRONT, HYQ_STAND_KFE_FRONT, \
    HYQ_STAND_HAA, HYQ_STAND_HFE_FRONT, HYQ_STAND_KFE_FRONT, \
    HYQ_STAND_HAA, HYQ_STAND_HFE_HIND,  HYQ_STAND_KFE_HIND,  \
    HYQ_STAND_HAA, HYQ_STAND_HFE_HIND,  HYQ_STAND_KFE_HIND }

/* The standing joints of one leg (legs 0, 1 are front). */
static inline void hyq_standing_leg(int leg, float q[3])
{
    const int front = (leg == HYQ_LF || leg == HYQ_RF);
    q[0] = HYQ_STAND_HAA;
    q[1] = front ? HYQ_STAND_HFE_FRONT : HYQ_STAND_HFE_HIND;
    q[2] = front ? HYQ_STAND_KFE_FRONT : HYQ_STAND_KFE_HIND;
}

#endif
