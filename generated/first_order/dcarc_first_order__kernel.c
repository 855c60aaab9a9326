/* generated from templates/kernel.c.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 48fe2912d379d3268750ef61d8c5617ac198ae6d86456e365bbdb351bf19c80b */
/* The control law of the design, printed by dcarc-gen from CasADi's SX instruction list
 * after common-subexpression elimination (double precision literals and math). */
#include <math.h>

#include "dcarc_first_order__kernel.h"

/* u of [33], theta_hat and x_c after one sample from (t, x, x_c, theta_hat, y_d): projection
 * [4], ZOH of [24] (61 CasADi instructions) */
/* control: (t, x[1], xc[0], theta_hat[3], yd[2]) -> (u, theta_next[3], xc_next[0]) */
void dcarc_first_order__k_control(const dcarc_real *t, const dcarc_real *x, const dcarc_real *xc,
                                  const dcarc_real *theta_hat, const dcarc_real *yd,
                                  dcarc_real *u, dcarc_real *theta_next, dcarc_real *xc_next)
{
    dcarc_real w0, w1, w2, w3, w4;
    /* inputs */
    const dcarc_real x_0 = x[0];
    const dcarc_real theta_hat_0 = theta_hat[0];
    const dcarc_real theta_hat_1 = theta_hat[1];
    const dcarc_real theta_hat_2 = theta_hat[2];
    const dcarc_real yd_0 = yd[0];
    const dcarc_real yd_1 = yd[1];
    (void)t;
    (void)xc;
    /* intermediate terms (39) */
    w0 = yd_0 * theta_hat_0;
    w1 = fabs(yd_0);
    w2 = yd_0 * w1;
    w3 = w2 * theta_hat_1;
    w0 = w0 + w3;
    w0 = w0 + theta_hat_2;
    w0 = yd_1 + w0;
    w3 = x_0 - yd_0;
    w4 = (-23.0) * w3;
    w0 = w0 + w4;
    w1 = 0.8 * w1;
    w4 = fabs(w2);
    w4 = 0.5 * w4;
    w1 = w1 + w4;
    w1 = w1 + 1.0;
    w4 = fabs(x_0);
    w4 = 0.02 * w4;
    w4 = 0.05 + w4;
    w1 = w1 + w4;
    w4 = 0.2785 * w1;
    w4 = w4 * w3;
    w4 = w4 / 0.005;
    w4 = tanh(w4);
    w1 = w1 * w4;
    w0 = w0 - w1;
    w1 = yd_0 * w3;
    w1 = 0.1 * w1;
    w1 = theta_hat_0 - w1;
    w1 = fmax(w1, 0.2);
    w1 = fmin(w1, 1.0);
    w2 = w2 * w3;
    w2 = 0.1 * w2;
    w2 = theta_hat_1 - w2;
    w2 = fmax(w2, 0.0);
    w2 = fmin(w2, 0.5);
    w3 = 0.1 * w3;
    w3 = theta_hat_2 - w3;
    w3 = fmax(w3, (-0.5));
    w3 = fmin(w3, 0.5);
    /* outputs */
    u[0] = w0;
    theta_next[0] = w1;
    theta_next[1] = w2;
    theta_next[2] = w3;
    (void)xc_next;
}

/* x_c(0) of [27] (0 CasADi instructions) */
/* xc0: (x0[1], yd0[2]) -> (xc0[0]) */
void dcarc_first_order__k_xc0(const dcarc_real *x0, const dcarc_real *yd0, dcarc_real *xc0)
{
    /* inputs */
    (void)x0;
    (void)yd0;
    /* intermediate terms (0) */
    /* outputs */
    (void)xc0;
}

/* y_d(t) and its derivatives (22 CasADi instructions) */
/* reference: (t) -> (yd[2]) */
void dcarc_first_order__k_reference(const dcarc_real *t, dcarc_real *yd)
{
    dcarc_real w0, w1, w2, w3;
    /* inputs */
    const dcarc_real t_0 = t[0];
    /* intermediate terms (13) */
    w0 = t_0 + t_0;
    w1 = sin(w0);
    w1 = 0.4 * w1;
    w1 = 1.0 + w1;
    w2 = 5.3 * t_0;
    w3 = sin(w2);
    w3 = 0.3 * w3;
    w1 = w1 + w3;
    w0 = cos(w0);
    w0 = 0.8 * w0;
    w2 = cos(w2);
    w2 = 1.5899999999999999 * w2;
    w0 = w0 + w2;
    /* outputs */
    yd[0] = w1;
    yd[1] = w0;
}
