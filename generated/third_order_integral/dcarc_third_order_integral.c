/* generated from templates/dcarc.c.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 609525d48754f896b4300a1dac5c0064dff8df1506af11f1a689f5093eba24c5 */
#include <math.h>

#include "dcarc_third_order_integral.h"
#include "dcarc_third_order_integral__kernel.h"

/* File-local (static) helpers and constants: no symbol of this file but the API is external. */
static const dcarc_real dcarc_theta0[DCARC_THIRD_ORDER_INTEGRAL_NP] = { 2.0, 1.0, 0.0 };

/* Plausibility limits: the operating domain widened by 10 times its width (x), and
 * 10 times the largest |y_d^(k)| over the time window plus 1 (yd); beyond them a
 * measurement is a sensor fault. */
static const dcarc_real dcarc_x_lo[DCARC_THIRD_ORDER_INTEGRAL_NX] = { -21.0, -31.5, -84.0 };
static const dcarc_real dcarc_x_hi[DCARC_THIRD_ORDER_INTEGRAL_NX] = { 21.0, 31.5, 84.0 };
static const dcarc_real dcarc_yd_abs[DCARC_THIRD_ORDER_INTEGRAL_NYD] = { 8.000000000000002,
    8.932531045552736, 14.000000000000004, 20.815719084938046 };

/* 1 when x (and yd, unless NULL) lie within the plausibility limits */
static int dcarc_plausible(const dcarc_real x[], const dcarc_real yd[])
{
    int i;
    for (i = 0; i < DCARC_THIRD_ORDER_INTEGRAL_NX; ++i) {
        if (x[i] < dcarc_x_lo[i] || x[i] > dcarc_x_hi[i]) {
            return 0;
        }
    }
    for (i = 0; yd != NULL && i < DCARC_THIRD_ORDER_INTEGRAL_NYD; ++i) {
        if (fabs(yd[i]) > dcarc_yd_abs[i]) {
            return 0;
        }
    }
    return 1;
}

/* 1 when v[0..count-1] are all finite */
static int dcarc_finite(const dcarc_real *v, int count)
{
    int i;
    for (i = 0; i < count; ++i) {
        if (!isfinite(v[i])) {
            return 0;
        }
    }
    return 1;
}

size_t dcarc_third_order_integral_state_size(void)
{
    return sizeof(dcarc_third_order_integral_state);
}

int dcarc_third_order_integral_init(dcarc_third_order_integral_state *s, const dcarc_real x0[],
                                    const dcarc_real yd0[])
{
    dcarc_real xc0[1];
    int i;
    if (s == NULL || x0 == NULL || yd0 == NULL) {
        return DCARC_THIRD_ORDER_INTEGRAL_ERR_NULL;
    }
    if (!dcarc_finite(x0, DCARC_THIRD_ORDER_INTEGRAL_NX) ||
        !dcarc_finite(yd0, DCARC_THIRD_ORDER_INTEGRAL_NYD)) {
        return DCARC_THIRD_ORDER_INTEGRAL_ERR_INPUT;
    }
    xc0[0] = 0.0;
    dcarc_third_order_integral__k_xc0(x0, yd0, xc0);
    if (!dcarc_finite(xc0, DCARC_THIRD_ORDER_INTEGRAL_NC)) {
        return DCARC_THIRD_ORDER_INTEGRAL_ERR_NUMERIC;
    }
    for (i = 0; i < DCARC_THIRD_ORDER_INTEGRAL_NP; ++i) {
        s->theta_hat[i] = dcarc_theta0[i];
    }
    for (i = 0; i < 1; ++i) {
        s->xc[i] = xc0[i];
    }
    s->steps = 0UL;
    return DCARC_THIRD_ORDER_INTEGRAL_OK;
}

/* The end of step and step_k: the new values into *s and *u when all are finite. */
static int dcarc_commit(dcarc_third_order_integral_state *s, dcarc_real u_new,
                        const dcarc_real th_new[], const dcarc_real xc_new[], dcarc_real *u)
{
    int i;
    if (!isfinite(u_new) ||
        !dcarc_finite(th_new, DCARC_THIRD_ORDER_INTEGRAL_NP) ||
        !dcarc_finite(xc_new, DCARC_THIRD_ORDER_INTEGRAL_NC)) {
        return DCARC_THIRD_ORDER_INTEGRAL_ERR_NUMERIC;
    }
    for (i = 0; i < DCARC_THIRD_ORDER_INTEGRAL_NP; ++i) {
        s->theta_hat[i] = th_new[i];
    }
    for (i = 0; i < DCARC_THIRD_ORDER_INTEGRAL_NC; ++i) {
        s->xc[i] = xc_new[i];
    }
    s->steps += 1UL;
    *u = u_new;
    return DCARC_THIRD_ORDER_INTEGRAL_OK;
}

int dcarc_third_order_integral_step(dcarc_third_order_integral_state *s, dcarc_real t,
                                    const dcarc_real x[], const dcarc_real yd[], dcarc_real *u)
{
    dcarc_real u_new = 0.0;
    dcarc_real th_new[DCARC_THIRD_ORDER_INTEGRAL_NP];
    dcarc_real xc_new[1];
    if (u != NULL) {
        *u = DCARC_THIRD_ORDER_INTEGRAL_SAFE_U;
    }
    if (s == NULL || x == NULL || yd == NULL || u == NULL) {
        return DCARC_THIRD_ORDER_INTEGRAL_ERR_NULL;
    }
    if (!isfinite(t) ||
        !dcarc_finite(x, DCARC_THIRD_ORDER_INTEGRAL_NX) ||
        !dcarc_finite(yd, DCARC_THIRD_ORDER_INTEGRAL_NYD)) {
        return DCARC_THIRD_ORDER_INTEGRAL_ERR_INPUT;
    }
    if (!dcarc_plausible(x, yd)) {
        return DCARC_THIRD_ORDER_INTEGRAL_ERR_IMPLAUSIBLE;
    }
    xc_new[0] = 0.0;
    dcarc_third_order_integral__k_control(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new);
    return dcarc_commit(s, u_new, th_new, xc_new, u);
}

void dcarc_third_order_integral_reference(dcarc_real t, dcarc_real yd[])
{
    if (yd != NULL) {
        dcarc_third_order_integral__k_reference(&t, yd);
    }
}
