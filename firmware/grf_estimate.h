/*
 * grf_estimate.h - vertical ground-reaction force of each foot from the
 * measured joint torques, as HyQ did without foot load cells:
 *     f = -(J^T)^-1 tau     (leg dynamics neglected),   F_z = (R_hb f)_z
 * J the 3x3 foot Jacobian of leg_kinematics (trunk axes), R_hb the trunk's
 * roll and pitch (trunk axes into the horizontal frame).  docs/realism.md.
 */
#ifndef HYQ_GRF_ESTIMATE_H
#define HYQ_GRF_ESTIMATE_H

#include "hyq_types.h"

/* fz[leg]: the force the ground exerts on the foot, vertical component [N];
 * 0 for a leg at a kinematic singularity (outside the joint limits). */
void grf_from_torque(const float q[HYQ_NUM_JOINTS], const float tau[HYQ_NUM_JOINTS],
                     float roll, float pitch, float fz[HYQ_NUM_LEGS]);

#endif
