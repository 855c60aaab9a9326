/* generated from templates/kernel.c.j2 by dcarc-gen 0.1.0, spec sha256 50a4d039eda8dd8ed74c6f69fff78ad2fab1d718d003552502ab84b7592aa7f8; do not edit */
/* The control law of the design, printed by dcarc-gen from CasADi's SX instruction
 * list after common-subexpression elimination (double precision literals and math). */
#include <math.h>

#include "dcarc_linear_motor_kernel.h"

/* u of [33], θ̂ and x_c after one sample from (t, x, x_c, θ̂, y_d): projection [4], ZOH of [24] (67 instructions) */
void dcarc_linear_motor_kernel_control(const double *t, const double *x, const double *xc, const double *theta_hat, const double *yd, double *u, double *theta_next, double *xc_next)
{
    double w0, w1, w2, w3, w4, w5, w6, w7, w8, w9, w10;
    (void)t;
    (void)xc;
    (void)xc_next;
    w0 = yd[2];
    w1 = yd[1];
    w2 = theta_hat[0];
    w3 = w1 * w2;
    w4 = w1 + w1;
    w4 = tanh(w4);
    w5 = theta_hat[1];
    w6 = w4 * w5;
    w3 = w3 + w6;
    w6 = theta_hat[2];
    w3 = w3 + w6;
    w0 = w0 + w3;
    w3 = -61.88854381999832;
    w7 = 40.0;
    w8 = x[0];
    w9 = yd[0];
    w8 = w8 - w9;
    w9 = w7 * w8;
    w10 = x[1];
    w10 = w10 - w1;
    w9 = w9 + w10;
    w3 = w3 * w9;
    w7 = w7 * w10;
    w3 = w3 - w7;
    w7 = 17.88854381999832;
    w7 = w7 * w8;
    w3 = w3 - w7;
    w0 = w0 + w3;
    w3 = 1.5;
    w7 = fabs(w1);
    w3 = w3 * w7;
    w7 = 0.9;
    w8 = fabs(w4);
    w7 = w7 * w8;
    w3 = w3 + w7;
    w7 = 2.0;
    w3 = w3 + w7;
    w8 = 0.2;
    w3 = w3 + w8;
    w3 = w3 * w3;
    w3 = w3 * w9;
    w10 = 0.04;
    w3 = w3 / w10;
    w0 = w0 - w3;
    u[0] = w0;
    w0 = 0.05;
    w1 = w1 * w9;
    w1 = w0 * w1;
    w2 = w2 - w1;
    w1 = 0.5;
    w2 = fmax(w2, w1);
    w2 = fmin(w2, w7);
    theta_next[0] = w2;
    w4 = w4 * w9;
    w0 = w0 * w4;
    w5 = w5 - w0;
    w0 = 0.1;
    w5 = fmax(w5, w0);
    w0 = 1.0;
    w5 = fmin(w5, w0);
    theta_next[1] = w5;
    w8 = w8 * w9;
    w6 = w6 - w8;
    w8 = -1.0;
    w6 = fmax(w6, w8);
    w6 = fmin(w6, w0);
    theta_next[2] = w6;
}

/* x_c(0) of [27] (0 instructions) */
void dcarc_linear_motor_kernel_xc0(const double *x0, const double *yd0, double *xc0)
{
    (void)x0;
    (void)yd0;
    (void)xc0;
}

/* y_d(t) and its derivatives (38 instructions) */
void dcarc_linear_motor_kernel_reference(const double *t, double *yd)
{
    double w0, w1, w2, w3, w4, w5, w6, w7, w8, w9;
    w0 = 0.1;
    w1 = 3.141592653589793;
    w2 = t[0];
    w1 = w1 * w2;
    w3 = sin(w1);
    w0 = w0 * w3;
    w4 = 1.0;
    w5 = -4.0;
    w6 = w2 * w2;
    w5 = w5 * w6;
    w5 = exp(w5);
    w4 = w4 - w5;
    w6 = w0 * w4;
    yd[0] = w6;
    w6 = 0.3141592653589793;
    w1 = cos(w1);
    w6 = w6 * w1;
    w1 = w4 * w6;
    w7 = -8.0;
    w2 = w7 * w2;
    w8 = w5 * w2;
    w9 = w0 * w8;
    w1 = w1 - w9;
    yd[1] = w1;
    w1 = w6 * w8;
    w9 = 0.9869604401089358;
    w9 = w9 * w3;
    w4 = w4 * w9;
    w1 = w1 + w4;
    w6 = w8 * w6;
    w2 = w2 * w8;
    w7 = w7 * w5;
    w2 = w2 + w7;
    w0 = w0 * w2;
    w6 = w6 + w0;
    w1 = w1 + w6;
    w1 = -w1;
    yd[2] = w1;
}
