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
/* leg_ik results. */
#define LEG_IK_OK             0   /* q is the in-limit solution */
#define LEG_IK_UNREACHABLE    1   /* out of reach: the knee was clamped */
#define LEG_IK_OUTSIDE_LIMITS 2   /* reachable, but only with a joint outside the URDF limits */
/* Inverse kinematics: the solution inside the URDF joint limits (both HAA
 * branches are tried: the foot may be below or above the HAA axis).  On an
 * error q is still within the limits (the nearest branch, clamped); it is
 * never an out-of-limit angle. */
int  leg_ik(int leg, const float p[3], float q[3]);
/* The clock-free HAA law: the HAA angle that puts the foot at lateral
 * position y (trunk frame) for the leg length set by HFE, KFE (q[1], q[2]),
 * and its rate for their rates qd[1], qd[2]; clamped to the HAA limits.  On
 * the trot generator's references it gives the generator's own HAA. */
void leg_haa_for_lateral(int leg, float y, const float q[3], const float qd[3], float *q0, float *qd0);
/* qd = J(q)^-1 pd; returns 0, or 1 near a singularity (qd set to 0). */
int  leg_ik_vel(int leg, const float q[3], const float pd[3], float qd[3]);
/* HAA joint origin of a leg in the trunk frame. */
void leg_hip_offset(int leg, float h[3]);

#endif
