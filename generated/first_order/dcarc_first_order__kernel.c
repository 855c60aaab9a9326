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
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    dcarc_real w4;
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
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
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

#ifdef DCARC_DIAG

/* as control, with the diagnostic outputs of the law (DCARC_DIAG builds) (93 CasADi
 * instructions) */
/* control_diag: (t, x[1], xc[0], theta_hat[3], yd[2]) -> (u, theta_next[3], xc_next[0], tau[3],
 * xi, alpha_a, alpha_s1, alpha_s2, k_s1, k_s1_required, h, gain_total, phi_d[3], phi_x[3]) */
void dcarc_first_order__k_control_diag(const dcarc_real *t, const dcarc_real *x,
                                       const dcarc_real *xc, const dcarc_real *theta_hat,
                                       const dcarc_real *yd, dcarc_real *u,
                                       dcarc_real *theta_next, dcarc_real *xc_next,
                                       dcarc_real *tau, dcarc_real *xi, dcarc_real *alpha_a,
                                       dcarc_real *alpha_s1, dcarc_real *alpha_s2,
                                       dcarc_real *k_s1, dcarc_real *k_s1_required, dcarc_real *h,
                                       dcarc_real *gain_total, dcarc_real *phi_d,
                                       dcarc_real *phi_x)
{
    dcarc_real w0;
    dcarc_real w1;
    dcarc_real w2;
    dcarc_real w3;
    dcarc_real w4;
    dcarc_real w5;
    dcarc_real w6;
    dcarc_real w7;
    dcarc_real w8;
    dcarc_real w9;
    dcarc_real w10;
    dcarc_real w11;
    dcarc_real w12;
    dcarc_real w13;
    dcarc_real w14;
    dcarc_real w15;
    dcarc_real w16;
    /* inputs */
    const dcarc_real x_0 = x[0];
    const dcarc_real theta_hat_0 = theta_hat[0];
    const dcarc_real theta_hat_1 = theta_hat[1];
    const dcarc_real theta_hat_2 = theta_hat[2];
    const dcarc_real yd_0 = yd[0];
    const dcarc_real yd_1 = yd[1];
    (void)t;
    (void)xc;
    /* intermediate terms (52) */
    w0 = yd_0 * theta_hat_0;
    w1 = fabs(yd_0);
    w2 = yd_0 * w1;
    w3 = w2 * theta_hat_1;
    w0 = w0 + w3;
    w0 = w0 + theta_hat_2;
    w0 = yd_1 + w0;
    w3 = x_0 - yd_0;
    w4 = (-23.0) * w3;
    w5 = w0 + w4;
    w1 = 0.8 * w1;
    w6 = fabs(w2);
    w6 = 0.5 * w6;
    w1 = w1 + w6;
    w1 = w1 + 1.0;
    w6 = fabs(x_0);
    w7 = 0.02 * w6;
    w7 = 0.05 + w7;
    w1 = w1 + w7;
    w7 = 0.2785 * w1;
    w7 = w7 * w3;
    w7 = w7 / 0.005;
    w7 = tanh(w7);
    w7 = w1 * w7;
    w5 = w5 - w7;
    w8 = yd_0 * w3;
    w9 = 0.1 * w8;
    w9 = theta_hat_0 - w9;
    w9 = fmax(w9, 0.2);
    w9 = fmin(w9, 1.0);
    w10 = w2 * w3;
    w11 = 0.1 * w10;
    w11 = theta_hat_1 - w11;
    w11 = fmax(w11, 0.0);
    w11 = fmin(w11, 0.5);
    w12 = 0.1 * w3;
    w12 = theta_hat_2 - w12;
    w12 = fmax(w12, (-0.5));
    w12 = fmin(w12, 0.5);
    w8 = -w8;
    w10 = -w10;
    w13 = -w3;
    w7 = -w7;
    w14 = w1 * w1;
    w14 = 0.2785 * w14;
    w14 = w14 / 0.005;
    w14 = 23.0 + w14;
    w15 = -yd_0;
    w2 = -w2;
    w16 = -x_0;
    w6 = x_0 * w6;
    w6 = -w6;
    /* outputs */
    u[0] = w5;
    theta_next[0] = w9;
    theta_next[1] = w11;
    theta_next[2] = w12;
    (void)xc_next;
    tau[0] = w8;
    tau[1] = w10;
    tau[2] = w13;
    xi[0] = w3;
    alpha_a[0] = w0;
    alpha_s1[0] = w4;
    alpha_s2[0] = w7;
    k_s1[0] = 23.0;
    k_s1_required[0] = 23.0;
    h[0] = w1;
    gain_total[0] = w14;
    phi_d[0] = w15;
    phi_d[1] = w2;
    phi_d[2] = -1.0;
    phi_x[0] = w16;
    phi_x[1] = w6;
    phi_x[2] = -1.0;
}
#endif
