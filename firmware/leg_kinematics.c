/*
 * leg_kinematics.c - closed-form kinematics of one HyQ leg, docs/reference/hyq.md
 * section 5.  Each leg moves in the plane that contains its HAA axis (no lateral
 * HAA-HFE offset), so FK is a planar two-link arm (HFE, KFE) rotated by HAA.
 * All geometry comes from the URDF through the generated header.
 */
#include "leg_kinematics.h"

#include <math.h>
#include "hyq_robot_params.h"
#include "hyq_types.h"

static const float k_hip[HYQ_NUM_LEGS][3] = HYQ_HIP_OFFSET_INIT;
static const float k_side[HYQ_NUM_LEGS] = HYQ_LEG_SIDE_INIT;   /* +1 left, -1 right */

/* |det J| below this [m^3] counts as singular; the nominal value is
 * l1 l2 L |sin q2| ~ 0.06 m^3, the KFE limits keep |sin q2| >= 0.34. */
#define LEG_DET_MIN 1e-6f

static int leg_is_front(int leg) { return leg == HYQ_LF || leg == HYQ_RF; }

void leg_hip_offset(int leg, float h[3])
{
    h[0] = k_hip[leg][0];
    h[1] = k_hip[leg][1];
    h[2] = k_hip[leg][2];
}

void leg_fk(int leg, const float q[3], float p[3])
{
    const float s = k_side[leg];
    const float q12 = q[1] + q[2];
    const float a = HYQ_L1 * sinf(q[1]) + HYQ_L2 * sinf(q12);   /* forward reach (negated) */
    const float b = HYQ_L1 * cosf(q[1]) + HYQ_L2 * cosf(q12);   /* downward reach below HFE */
    const float l = HYQ_D0 + b;                                  /* distance below the HAA axis */
    p[0] = k_hip[leg][0] - a;
    p[1] = k_hip[leg][1] - s * sinf(q[0]) * l;
    p[2] = k_hip[leg][2] - cosf(q[0]) * l;
}

void leg_jacobian(int leg, const float q[3], float J[3][3])
{
    const float s = k_side[leg];
    const float q12 = q[1] + q[2];
    const float s0 = sinf(q[0]), c0 = cosf(q[0]);
    const float l2s = HYQ_L2 * sinf(q12), l2c = HYQ_L2 * cosf(q12);
    const float a = HYQ_L1 * sinf(q[1]) + l2s;
    const float b = HYQ_L1 * cosf(q[1]) + l2c;
    const float l = HYQ_D0 + b;
    J[0][0] = 0.0f;         J[0][1] = -b;          J[0][2] = -l2c;
    J[1][0] = -s * c0 * l;  J[1][1] = s * s0 * a;  J[1][2] = s * s0 * l2s;
    J[2][0] = s0 * l;       J[2][1] = c0 * a;      J[2][2] = c0 * l2s;
}

int leg_ik(int leg, const float p[3], float q[3])
{
    const float s = k_side[leg];
    const float x = p[0] - k_hip[leg][0];
    const float y = p[1] - k_hip[leg][1];
    const float z = p[2] - k_hip[leg][2];
    const float h = sqrtf(y * y + z * z) - HYQ_D0;   /* reach below HFE in the leg plane */
    float d = (x * x + h * h - HYQ_L1 * HYQ_L1 - HYQ_L2 * HYQ_L2) / (2.0f * HYQ_L1 * HYQ_L2);
    int clamped = 0;
    if (d > 1.0f) { d = 1.0f; clamped = 1; }
    if (d < -1.0f) { d = -1.0f; clamped = 1; }
    q[0] = -s * atan2f(y, -z);
    /* Knees face each other: front knees bend backward (q2 < 0), hind forward. */
    q[2] = leg_is_front(leg) ? -acosf(d) : acosf(d);
    q[1] = atan2f(-x, h) - atan2f(HYQ_L2 * sinf(q[2]), HYQ_L1 + HYQ_L2 * cosf(q[2]));
    return clamped;
}

int leg_ik_vel(int leg, const float q[3], const float pd[3], float qd[3])
{
    float J[3][3];
    leg_jacobian(leg, q, J);
    /* Cramer's rule via the adjugate: 3x3, no pivoting needed away from the
     * (out-of-limits) singularities. */
    const float c00 = J[1][1] * J[2][2] - J[1][2] * J[2][1];
    const float c01 = J[1][2] * J[2][0] - J[1][0] * J[2][2];
    const float c02 = J[1][0] * J[2][1] - J[1][1] * J[2][0];
    const float det = J[0][0] * c00 + J[0][1] * c01 + J[0][2] * c02;
    if (fabsf(det) < LEG_DET_MIN) {
        qd[0] = qd[1] = qd[2] = 0.0f;
        return 1;
    }
    const float inv[3][3] = {
        { c00, J[0][2] * J[2][1] - J[0][1] * J[2][2], J[0][1] * J[1][2] - J[0][2] * J[1][1] },
        { c01, J[0][0] * J[2][2] - J[0][2] * J[2][0], J[0][2] * J[1][0] - J[0][0] * J[1][2] },
        { c02, J[0][1] * J[2][0] - J[0][0] * J[2][1], J[0][0] * J[1][1] - J[0][1] * J[1][0] },
    };
    for (int r = 0; r < 3; ++r)
        qd[r] = (inv[r][0] * pd[0] + inv[r][1] * pd[1] + inv[r][2] * pd[2]) / det;
    return 0;
}
