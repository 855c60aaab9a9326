/* generated from templates/dcarc.c.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 dbff2ebf0501bf9849214c02be426a41f15f233e527e8729196809fc1dd26079 */
#include <math.h>

#include "dcarc_pendulum_actuator.h"
#include "dcarc_pendulum_actuator__kernel.h"

/* File-local (static) helpers and constants: no symbol of this file but the API is external. */
static const dcarc_real dcarc_theta0[DCARC_PENDULUM_ACTUATOR_NP] = { 10.0, 0.3, 25.0, 0.0 };

/* Plausibility limits: the operating domain widened by 10 times its width (x), and
 * 10 times the largest |y_d^(k)| over the time window plus 1 (yd); beyond them a
 * measurement is a sensor fault. */
static const dcarc_real dcarc_x_lo[DCARC_PENDULUM_ACTUATOR_NX] = { -12.6, -16.8, -420.0 };
static const dcarc_real dcarc_x_hi[DCARC_PENDULUM_ACTUATOR_NX] = { 12.6, 16.8, 420.0 };
static const dcarc_real dcarc_yd_abs[DCARC_PENDULUM_ACTUATOR_NYD] = { 5.000000000000001,
    6.300000000000002, 9.290000000000001, 16.167 };

/* 1 when x (and yd, unless NULL) lie within the plausibility limits */
static int dcarc_plausible(const dcarc_real x[], const dcarc_real yd[])
{
    int i;
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NX; ++i) {
        if (x[i] < dcarc_x_lo[i] || x[i] > dcarc_x_hi[i]) {
            return 0;
        }
    }
    for (i = 0; yd != NULL && i < DCARC_PENDULUM_ACTUATOR_NYD; ++i) {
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

size_t dcarc_pendulum_actuator_state_size(void)
{
    return sizeof(dcarc_pendulum_actuator_state);
}

int dcarc_pendulum_actuator_init(dcarc_pendulum_actuator_state *s, const dcarc_real x0[],
                                 const dcarc_real yd0[])
{
    dcarc_real xc0[1];
    int i;
    if (s == NULL || x0 == NULL || yd0 == NULL) {
        return DCARC_PENDULUM_ACTUATOR_ERR_NULL;
    }
    if (!dcarc_finite(x0, DCARC_PENDULUM_ACTUATOR_NX) ||
        !dcarc_finite(yd0, DCARC_PENDULUM_ACTUATOR_NYD)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_INPUT;
    }
    xc0[0] = 0.0;
    dcarc_pendulum_actuator__k_xc0(x0, yd0, xc0);
    if (!dcarc_finite(xc0, DCARC_PENDULUM_ACTUATOR_NC)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_NUMERIC;
    }
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NP; ++i) {
        s->theta_hat[i] = dcarc_theta0[i];
    }
    for (i = 0; i < 1; ++i) {
        s->xc[i] = xc0[i];
    }
    s->steps = 0UL;
    return DCARC_PENDULUM_ACTUATOR_OK;
}

/* The end of step and step_k: the new values into *s and *u when all are finite. */
static int dcarc_commit(dcarc_pendulum_actuator_state *s, dcarc_real u_new,
                        const dcarc_real th_new[], const dcarc_real xc_new[], dcarc_real *u)
{
    int i;
    if (!isfinite(u_new) ||
        !dcarc_finite(th_new, DCARC_PENDULUM_ACTUATOR_NP) ||
        !dcarc_finite(xc_new, DCARC_PENDULUM_ACTUATOR_NC)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_NUMERIC;
    }
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NP; ++i) {
        s->theta_hat[i] = th_new[i];
    }
    for (i = 0; i < DCARC_PENDULUM_ACTUATOR_NC; ++i) {
        s->xc[i] = xc_new[i];
    }
    s->steps += 1UL;
    *u = u_new;
    return DCARC_PENDULUM_ACTUATOR_OK;
}

int dcarc_pendulum_actuator_step(dcarc_pendulum_actuator_state *s, dcarc_real t,
                                 const dcarc_real x[], const dcarc_real yd[], dcarc_real *u)
{
    dcarc_real u_new = 0.0;
    dcarc_real th_new[DCARC_PENDULUM_ACTUATOR_NP];
    dcarc_real xc_new[1];
    if (u != NULL) {
        *u = DCARC_PENDULUM_ACTUATOR_SAFE_U;
    }
    if (s == NULL || x == NULL || yd == NULL || u == NULL) {
        return DCARC_PENDULUM_ACTUATOR_ERR_NULL;
    }
    if (!isfinite(t) ||
        !dcarc_finite(x, DCARC_PENDULUM_ACTUATOR_NX) ||
        !dcarc_finite(yd, DCARC_PENDULUM_ACTUATOR_NYD)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_INPUT;
    }
    if (!dcarc_plausible(x, yd)) {
        return DCARC_PENDULUM_ACTUATOR_ERR_IMPLAUSIBLE;
    }
    xc_new[0] = 0.0;
    dcarc_pendulum_actuator__k_control(&t, x, s->xc, s->theta_hat, yd, &u_new, th_new, xc_new);
    return dcarc_commit(s, u_new, th_new, xc_new, u);
}

void dcarc_pendulum_actuator_reference(dcarc_real t, dcarc_real yd[])
{
    if (yd != NULL) {
        dcarc_pendulum_actuator__k_reference(&t, yd);
    }
}
