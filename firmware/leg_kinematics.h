/*
 * leg_kinematics.h - closed-form kinematics of one HyQ leg (HAA, HFE, KFE).
 * Positions are of the foot-sphere centre in the trunk frame (x forward, y left,
 * z up).  Geometry comes from the generated hyq_robot_params.h (URDF).
 * Conventions: docs/architecture.md and docs/reference/hyq.md §1, §5.
 */
#ifndef HYQ_LEG_KINEMATICS_H
#define HYQ_LEG_KINEMATICS_H

/* q = {HAA, HFE, KFE} [rad]; p = foot centre [m]. */
void leg_fk(int leg, const float q[3], float p[3]);
/* J[r][c] = d p_r / d q_c. */
void leg_jacobian(int leg, const float q[3], float J[3][3]);
/* Inverse kinematics; returns 0, or 1 when the target was out of reach and
 * the knee was clamped (q is then the nearest reachable configuration). */
int  leg_ik(int leg, const float p[3], float q[3]);
/* qd = J(q)^-1 pd; returns 0, or 1 near a singularity (qd set to 0). */
int  leg_ik_vel(int leg, const float q[3], const float pd[3], float qd[3]);
/* HAA joint origin of a leg in the trunk frame. */
void leg_hip_offset(int leg, float h[3]);

#endif
