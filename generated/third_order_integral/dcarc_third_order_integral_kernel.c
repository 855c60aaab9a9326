/* generated from templates/kernel.c.j2 by dcarc-gen 0.1.0, spec sha256 2b210bb89e386e41f0ed658a3650cf95ab2426302a3cb80feaf7dcc329185cc7; do not edit */
/* The control law of the design, printed by dcarc-gen from CasADi's SX instruction
 * list after common-subexpression elimination (double precision literals and math). */
#include <math.h>

#include "dcarc_third_order_integral_kernel.h"

/* u of [33], θ̂ and x_c after one sample from (t, x, x_c, θ̂, y_d): projection [4], ZOH of [24] (94 instructions) */
void dcarc_third_order_integral_kernel_control(const double *t, const double *x, const double *xc, const double *theta_hat, const double *yd, double *u, double *theta_next, double *xc_next)
{
    double w0, w1, w2, w3, w4, w5, w6, w7, w8, w9, w10, w11, w12, w13, w14, w15;
    (void)t;
    w0 = yd[3];
    w1 = yd[2];
    w2 = theta_hat[0];
    w3 = w1 * w2;
    w4 = yd[1];
    w5 = theta_hat[1];
    w6 = w4 * w5;
    w3 = w3 + w6;
    w6 = yd[0];
    w7 = sin(w6);
    w8 = theta_hat[2];
    w9 = w7 * w8;
    w3 = w3 + w9;
    w0 = w0 + w3;
    w3 = -1257.333481724852;
    w9 = 1175.0;
    w10 = x[0];
    w10 = w10 - w6;
    w6 = w9 * w10;
    w11 = 60.0;
    w12 = x[1];
    w12 = w12 - w4;
    w13 = w11 * w12;
    w6 = w6 + w13;
    w13 = x[2];
    w13 = w13 - w1;
    w6 = w6 + w13;
    w14 = 216.38031989369705;
    w15 = xc[0];
    w14 = w14 * w15;
    w6 = w6 + w14;
    w3 = w3 * w6;
    w14 = 7499.999999999999;
    w14 = w14 * w10;
    w3 = w3 - w14;
    w9 = w9 * w12;
    w11 = w11 * w13;
    w9 = w9 + w11;
    w3 = w3 - w9;
    w9 = 43.28990078144146;
    w9 = w9 * w15;
    w11 = 1209.7916009441474;
    w11 = w11 * w10;
    w9 = w9 + w11;
    w11 = 176.28123633665348;
    w11 = w11 * w12;
    w9 = w9 + w11;
    w3 = w3 - w9;
    w0 = w0 + w3;
    w3 = 3.0;
    w9 = fabs(w1);
    w3 = w3 * w9;
    w9 = fabs(w4);
    w9 = w9 + w9;
    w3 = w3 + w9;
    w9 = fabs(w7);
    w9 = w9 + w9;
    w3 = w3 + w9;
    w9 = 0.1;
    w3 = w3 + w9;
    w3 = w3 * w3;
    w3 = w3 * w6;
    w9 = 0.04;
    w3 = w3 / w9;
    w0 = w0 - w3;
    u[0] = w0;
    w0 = 0.002;
    w1 = w1 * w6;
    w1 = w0 * w1;
    w2 = w2 - w1;
    w1 = 1.0;
    w2 = fmax(w2, w1);
    w3 = 4.0;
    w2 = fmin(w2, w3);
    theta_next[0] = w2;
    w4 = w4 * w6;
    w4 = w0 * w4;
    w5 = w5 - w4;
    w4 = 0.0;
    w5 = fmax(w5, w4);
    w4 = 2.0;
    w5 = fmin(w5, w4);
    theta_next[1] = w5;
    w7 = w7 * w6;
    w0 = w0 * w7;
    w8 = w8 - w0;
    w0 = -1.0;
    w8 = fmax(w8, w0);
    w8 = fmin(w8, w1);
    theta_next[2] = w8;
    w8 = 0.0034661192864880626;
    w8 = w8 * w10;
    w15 = w15 + w8;
    xc_next[0] = w15;
}

/* x_c(0) of [27] (18 instructions) */
void dcarc_third_order_integral_kernel_xc0(const double *x0, const double *yd0, double *xc0)
{
    double w0, w1, w2, w3, w4;
    w0 = -0.004621492381984084;
    w1 = 1175.0;
    w2 = x0[0];
    w3 = yd0[0];
    w2 = w2 - w3;
    w1 = w1 * w2;
    w2 = 60.0;
    w3 = x0[1];
    w4 = yd0[1];
    w3 = w3 - w4;
    w2 = w2 * w3;
    w1 = w1 + w2;
    w2 = x0[2];
    w3 = yd0[2];
    w2 = w2 - w3;
    w1 = w1 + w2;
    w0 = w0 * w1;
    xc0[0] = w0;
}

/* y_d(t) and its derivatives (26 instructions) */
void dcarc_third_order_integral_kernel_reference(const double *t, double *yd)
{
    double w0, w1, w2, w3, w4, w5;
    w0 = 0.5;
    w1 = t[0];
    w2 = sin(w1);
    w2 = w0 * w2;
    w3 = 0.2;
    w4 = w1 + w1;
    w5 = cos(w4);
    w3 = w3 * w5;
    w3 = w2 - w3;
    yd[0] = w3;
    w1 = cos(w1);
    w0 = w0 * w1;
    w1 = 0.4;
    w4 = sin(w4);
    w1 = w1 * w4;
    w1 = w0 + w1;
    yd[1] = w1;
    w1 = 0.8;
    w1 = w1 * w5;
    w1 = w1 - w2;
    yd[2] = w1;
    w1 = 1.6;
    w1 = w1 * w4;
    w1 = w1 + w0;
    w1 = -w1;
    yd[3] = w1;
}
