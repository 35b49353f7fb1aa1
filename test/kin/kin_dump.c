/*
 * kin_dump.c - a tiny host program that exposes the firmware's leg kinematics
 * to test/py/test_kinematics_urdf.py: reads lines "leg q0 q1 q2" on stdin and
 * prints "px py pz J00 J01 J02 J10 J11 J12 J20 J21 J22" (float32 results,
 * printed with 9 significant digits so nothing is lost).
 */
#include <stdio.h>
#include "hyq_types.h"
#include "leg_kinematics.h"

int main(void)
{
    int leg;
    double q_in[3];
    while (scanf("%d %lf %lf %lf", &leg, &q_in[0], &q_in[1], &q_in[2]) == 4) {
        if (leg < 0 || leg >= HYQ_NUM_LEGS) {
            fprintf(stderr, "kin_dump: leg %d out of range\n", leg);
            return 2;
        }
        const float q[3] = { (float)q_in[0], (float)q_in[1], (float)q_in[2] };
        float p[3], J[3][3];
        leg_fk(leg, q, p);
        leg_jacobian(leg, q, J);
        printf("%.9g %.9g %.9g", (double)p[0], (double)p[1], (double)p[2]);
        for (int r = 0; r < 3; ++r)
            for (int c = 0; c < 3; ++c) printf(" %.9g", (double)J[r][c]);
        printf("\n");
    }
    return 0;
}
