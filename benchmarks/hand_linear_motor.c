/* A hand-written C implementation of the linear-motor DCARC law (benchmark baseline).
 *
 * What an expert writes by hand for examples/linear_motor.yaml: plant
 * x2' = -b x2 - fc tanh(x2/0.5) - d + u, n = 2, no compensator, quadratic robust
 * term, constant k_s1 (delta_phi auto is constant). The design constants come
 * from the tool's report (passed as -D flags by benchmarks/run.py), the same
 * numbers anyone would copy from `dcarc-gen check`. */
#include <math.h>

#ifndef HM_L1
#error "compile with the design constants (see benchmarks/run.py)"
#endif

typedef struct { double theta_hat[3]; } hm_state;

static const double hm_lo[3] = {HM_BMIN, HM_FCMIN, HM_DMIN};
static const double hm_hi[3] = {HM_BMAX, HM_FCMAX, HM_DMAX};
static const double hm_tg[3] = {HM_TGB, HM_TGFC, HM_TGD};

double hm_step(hm_state *s, const double x[2], const double yd[3])
{
    const double e1 = x[0] - yd[0], e2 = x[1] - yd[1];
    const double xi = HM_L1 * e1 + e2;
    const double th = tanh(yd[1] / 0.5);
    const double phi[3] = {-yd[1], -th, -1.0};
    const double h = HM_THB * fabs(phi[0]) + HM_THFC * fabs(phi[1]) + HM_THD + HM_DELTA;
    const double u = yd[2] - (phi[0] * s->theta_hat[0] + phi[1] * s->theta_hat[1]
                              + phi[2] * s->theta_hat[2])
                     - HM_KS1 * xi - HM_L1 * e2 - HM_BTP * e1 - h * h * xi / (4.0 * HM_EPS);
    int i;
    for (i = 0; i < 3; ++i) {
        double v = s->theta_hat[i] + hm_tg[i] * phi[i] * xi;
        s->theta_hat[i] = v < hm_lo[i] ? hm_lo[i] : (v > hm_hi[i] ? hm_hi[i] : v);
    }
    return u;
}
