/* A hand-written C implementation of the linear-motor DCARC law (benchmark baseline).
 *
 * What an expert writes by hand for examples/linear_motor.yaml: plant
 * x2' = -b x2 - fc tanh(x2/0.5) - d + u, n = 2, no compensator, quadratic robust
 * term, constant k_s1 (delta_phi auto is constant). Same maths as the generated
 * step, without its input, plausibility and output checks. */
#include "hand_law.h"

hm_real hm_step(hm_state *s, const hm_real x[2], const hm_real yd[3])
{
    static const hm_real lo[3] = {HM_R(HM_LO0), HM_R(HM_LO1), HM_R(HM_LO2)};
    static const hm_real hi[3] = {HM_R(HM_HI0), HM_R(HM_HI1), HM_R(HM_HI2)};
    static const hm_real tg[3] = {HM_R(HM_TG0), HM_R(HM_TG1), HM_R(HM_TG2)};
    const hm_real e1 = x[0] - yd[0], e2 = x[1] - yd[1];
    const hm_real xi = HM_R(HM_L1) * e1 + e2;
    const hm_real th = HM_TANH(yd[1] * HM_R(2.0));
    const hm_real phi[3] = {-yd[1], -th, HM_R(-1.0)};
    const hm_real h = HM_R(HM_TM0) * HM_ABS(phi[0]) + HM_R(HM_TM1) * HM_ABS(phi[1])
                      + HM_R(HM_TM2) + HM_R(HM_DELTA);
    const hm_real u = yd[2] - (phi[0] * s->theta_hat[0] + phi[1] * s->theta_hat[1]
                               + phi[2] * s->theta_hat[2])
                      - HM_R(HM_KS1) * xi - HM_R(HM_L1) * e2 - HM_R(HM_BTP) * e1
                      - h * h * xi / HM_R(4.0 * HM_EPS);
    int i;
    for (i = 0; i < 3; ++i) {
        hm_real v = s->theta_hat[i] + tg[i] * phi[i] * xi;
        s->theta_hat[i] = v < lo[i] ? lo[i] : (v > hi[i] ? hi[i] : v);
    }
    return u;
}
