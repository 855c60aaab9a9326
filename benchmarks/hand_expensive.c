/* A hand-written C implementation of the DCARC law of benchmarks/expensive_regressor.yaml
 * (benchmark baseline of a trigonometric law).
 *
 * Plant x2' = -a x2 - b sin(x1) cos(x2) - c exp(-x1^2) tanh(x2/0.5) - d atan(x1 x2) + u:
 * with desired compensation the regressor is evaluated at the reference (phi_d), so the
 * law needs sin, cos, exp, tanh and atan of yd once per step. Same maths as the generated
 * step, without its input, plausibility and output checks. */
#include "hand_law.h"

hm_real hm_step(hm_state *s, const hm_real x[2], const hm_real yd[3])
{
    static const hm_real lo[4] = {HM_R(HM_LO0), HM_R(HM_LO1), HM_R(HM_LO2), HM_R(HM_LO3)};
    static const hm_real hi[4] = {HM_R(HM_HI0), HM_R(HM_HI1), HM_R(HM_HI2), HM_R(HM_HI3)};
    static const hm_real tg[4] = {HM_R(HM_TG0), HM_R(HM_TG1), HM_R(HM_TG2), HM_R(HM_TG3)};
    const hm_real e1 = x[0] - yd[0], e2 = x[1] - yd[1];
    const hm_real xi = HM_R(HM_L1) * e1 + e2;
    const hm_real phi[4] = {-yd[1], -HM_SIN(yd[0]) * HM_COS(yd[1]),
                            -HM_EXP(-yd[0] * yd[0]) * HM_TANH(yd[1] * HM_R(2.0)),
                            -HM_ATAN(yd[0] * yd[1])};
    const hm_real h = HM_R(HM_TM0) * HM_ABS(phi[0]) + HM_R(HM_TM1) * HM_ABS(phi[1])
                      + HM_R(HM_TM2) * HM_ABS(phi[2]) + HM_R(HM_TM3) * HM_ABS(phi[3])
                      + HM_R(HM_DELTA);
    const hm_real u = yd[2] - (phi[0] * s->theta_hat[0] + phi[1] * s->theta_hat[1]
                               + phi[2] * s->theta_hat[2] + phi[3] * s->theta_hat[3])
                      - HM_R(HM_KS1) * xi - HM_R(HM_L1) * e2 - HM_R(HM_BTP) * e1
                      - h * h * xi / HM_R(4.0 * HM_EPS);
    int i;
    for (i = 0; i < 4; ++i) {
        hm_real v = s->theta_hat[i] + tg[i] * phi[i] * xi;
        s->theta_hat[i] = v < lo[i] ? lo[i] : (v > hi[i] ? hi[i] : v);
    }
    return u;
}
