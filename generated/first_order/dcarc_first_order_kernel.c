/* generated from templates/kernel.c.j2 by dcarc-gen 0.1.0, spec sha256 54c7a7c797cd73a68bed6c8cd3abae8c4cae52cea98f023c2392118f4537d13b; do not edit */
/* The control law of the design, printed by dcarc-gen from CasADi's SX instruction
 * list after common-subexpression elimination (double precision literals and math). */
#include <math.h>

#include "dcarc_first_order_kernel.h"

/* u of [33], θ̂ and x_c after one sample from (t, x, x_c, θ̂, y_d): projection [4], ZOH of [24] (61 instructions) */
void dcarc_first_order_kernel_control(const double *t, const double *x, const double *xc, const double *theta_hat, const double *yd, double *u, double *theta_next, double *xc_next)
{
    double w0, w1, w2, w3, w4, w5, w6, w7, w8, w9, w10, w11, w12;
    (void)t;
    (void)xc;
    (void)xc_next;
    w0 = yd[1];
    w1 = yd[0];
    w2 = theta_hat[0];
    w3 = w1 * w2;
    w4 = fabs(w1);
    w5 = w1 * w4;
    w6 = theta_hat[1];
    w7 = w5 * w6;
    w3 = w3 + w7;
    w7 = theta_hat[2];
    w3 = w3 + w7;
    w0 = w0 + w3;
    w3 = -23.0;
    w8 = x[0];
    w9 = w8 - w1;
    w3 = w3 * w9;
    w0 = w0 + w3;
    w3 = 0.8;
    w3 = w3 * w4;
    w4 = 0.5;
    w10 = fabs(w5);
    w10 = w4 * w10;
    w3 = w3 + w10;
    w10 = 1.0;
    w3 = w3 + w10;
    w11 = 0.05;
    w12 = 0.02;
    w8 = fabs(w8);
    w12 = w12 * w8;
    w11 = w11 + w12;
    w3 = w3 + w11;
    w11 = 0.2785;
    w11 = w11 * w3;
    w11 = w11 * w9;
    w12 = 0.005;
    w11 = w11 / w12;
    w11 = tanh(w11);
    w3 = w3 * w11;
    w0 = w0 - w3;
    u[0] = w0;
    w0 = 0.1;
    w1 = w1 * w9;
    w1 = w0 * w1;
    w2 = w2 - w1;
    w1 = 0.2;
    w2 = fmax(w2, w1);
    w2 = fmin(w2, w10);
    theta_next[0] = w2;
    w5 = w5 * w9;
    w5 = w0 * w5;
    w6 = w6 - w5;
    w5 = 0.0;
    w6 = fmax(w6, w5);
    w6 = fmin(w6, w4);
    theta_next[1] = w6;
    w0 = w0 * w9;
    w7 = w7 - w0;
    w0 = -0.5;
    w7 = fmax(w7, w0);
    w7 = fmin(w7, w4);
    theta_next[2] = w7;
}

/* x_c(0) of [27] (0 instructions) */
void dcarc_first_order_kernel_xc0(const double *x0, const double *yd0, double *xc0)
{
    (void)x0;
    (void)yd0;
    (void)xc0;
}

/* y_d(t) and its derivatives (22 instructions) */
void dcarc_first_order_kernel_reference(const double *t, double *yd)
{
    double w0, w1, w2, w3, w4;
    w0 = 1.0;
    w1 = 0.4;
    w2 = t[0];
    w3 = w2 + w2;
    w4 = sin(w3);
    w1 = w1 * w4;
    w0 = w0 + w1;
    w1 = 0.3;
    w4 = 5.3;
    w4 = w4 * w2;
    w2 = sin(w4);
    w1 = w1 * w2;
    w0 = w0 + w1;
    yd[0] = w0;
    w0 = 0.8;
    w3 = cos(w3);
    w0 = w0 * w3;
    w3 = 1.5899999999999999;
    w4 = cos(w4);
    w3 = w3 * w4;
    w0 = w0 + w3;
    yd[1] = w0;
}
