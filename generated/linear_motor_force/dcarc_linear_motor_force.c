/* generated from templates/dcarc.c.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 a26420d475b575693adf5336ccd71185f7e11836f7cdba168f7dd387071d6cc4 */
#include <math.h>

#include "dcarc_linear_motor_force.h"
#include "dcarc_linear_motor_force__kernel.h"

/* File-local (static) helpers and constants: no symbol of this file but the API is external. */
static const dcarc_real dcarc_theta0[DCARC_LINEAR_MOTOR_FORCE_NP] = { 1.0, 0.5, 0.0, 60.0 };

/* Plausibility limits: the operating domain widened by 10 times its width (x), and
 * 10 times the largest |y_d^(k)| over the time window plus 1 (yd); beyond them a
 * measurement is a sensor fault. */
static const dcarc_real dcarc_x_lo[DCARC_LINEAR_MOTOR_FORCE_NX] = { -4.2, -21.0, -840.0 };
static const dcarc_real dcarc_x_hi[DCARC_LINEAR_MOTOR_FORCE_NX] = { 4.2, 21.0, 840.0 };
static const dcarc_real dcarc_yd_abs[DCARC_LINEAR_MOTOR_FORCE_NYD] = { 2.0000000000000004,
    4.152613979234501, 14.187168925745283, 79.61788696663427 };

/* 1 when x (and yd, unless NULL) lie within the plausibility limits */
static int dcarc_plausible(const dcarc_real x[], const dcarc_real yd[])
{
    int i;
    for (i = 0; i < DCARC_LINEAR_MOTOR_FORCE_NX; ++i) {
        if (x[i] < dcarc_x_lo[i] || x[i] > dcarc_x_hi[i]) {
            return 0;
        }
    }
    for (i = 0; yd != NULL && i < DCARC_LINEAR_MOTOR_FORCE_NYD; ++i) {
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

size_t dcarc_linear_motor_force_state_size(void)
{
    return sizeof(dcarc_linear_motor_force_state);
}

int dcarc_linear_motor_force_init(dcarc_linear_motor_force_state *s, const dcarc_real x0[],
                                  const dcarc_real yd0[])
{
    dcarc_real xc0[1];
    int i;
    if (s == NULL || x0 == NULL || yd0 == NULL) {
        return DCARC_LINEAR_MOTOR_FORCE_ERR_NULL;
    }
    if (!dcarc_finite(x0, DCARC_LINEAR_MOTOR_FORCE_NX) ||
        !dcarc_finite(yd0, DCARC_LINEAR_MOTOR_FORCE_NYD)) {
        return DCARC_LINEAR_MOTOR_FORCE_ERR_INPUT;
    }
    xc0[0] = 0.0;
    dcarc_linear_motor_force__k_xc0(x0, yd0, xc0);
    if (!dcarc_finite(xc0, DCARC_LINEAR_MOTOR_FORCE_NC)) {
        return DCARC_LINEAR_MOTOR_FORCE_ERR_NUMERIC;
    }
    for (i = 0; i < DCARC_LINEAR_MOTOR_FORCE_NP; ++i) {
        s->theta_hat[i] = dcarc_theta0[i];
    }
    for (i = 0; i < 1; ++i) {
        s->xc[i] = xc0[i];
    }
    s->steps = 0UL;
    return DCARC_LINEAR_MOTOR_FORCE_OK;
}

/* The end of step and step_k: the new values into *s and *u when all are finite. */
static int dcarc_commit(dcarc_linear_motor_force_state *s, dcarc_real u_new,
                        const dcarc_real th_new[], const dcarc_real xc_new[], dcarc_real *u)
{
    int i;
    if (!isfinite(u_new) ||
        !dcarc_finite(th_new, DCARC_LINEAR_MOTOR_FORCE_NP) ||
        !dcarc_finite(xc_new, DCARC_LINEAR_MOTOR_FORCE_NC)) {
        return DCARC_LINEAR_MOTOR_FORCE_ERR_NUMERIC;
    }
    for (i = 0; i < DCARC_LINEAR_MOTOR_FORCE_NP; ++i) {
        s->theta_hat[i] = th_new[i];
    }
    for (i = 0; i < DCARC_LINEAR_MOTOR_FORCE_NC; ++i) {
        s->xc[i] = xc_new[i];
    }
    s->steps += 1UL;
    *u = u_new;
    return DCARC_LINEAR_MOTOR_FORCE_OK;
}

int dcarc_linear_motor_force_step(dcarc_linear_motor_force_state *s, dcarc_real t,
                                  const dcarc_real x[], const dcarc_real yd[], dcarc_real *u)
{
    dcarc_real u_new = 0.0;
    dcarc_real th_new[DCARC_LINEAR_MOTOR_FORCE_NP];
    dcarc_real xc_new[1];
    if (u != NULL) {
        *u = DCARC_LINEAR_MOTOR_FORCE_SAFE_U;
    }
    if (s == NULL || x == NULL || yd == NULL || u == NULL) {
        return DCARC_LINEAR_MOTOR_FORCE_ERR_NULL;
    }
    if (!isfinite(t) ||
        !dcarc_finite(x, DCARC_LINEAR_MOTOR_FORCE_NX) ||
        !dcarc_finite(yd, DCARC_LINEAR_MOTOR_FORCE_NYD)) {
        return DCARC_LINEAR_MOTOR_FORCE_ERR_INPUT;
    }
    if (!dcarc_plausible(x, yd)) {
        return DCARC_LINEAR_MOTOR_FORCE_ERR_IMPLAUSIBLE;
    }
    xc_new[0] = 0.0;
    dcarc_linear_motor_force__k_control(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new);
    return dcarc_commit(s, u_new, th_new, xc_new, u);
}

void dcarc_linear_motor_force_reference(dcarc_real t, dcarc_real yd[])
{
    if (yd != NULL) {
        dcarc_linear_motor_force__k_reference(&t, yd);
    }
}
