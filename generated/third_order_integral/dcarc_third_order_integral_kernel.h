/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0, spec sha256 2b210bb89e386e41f0ed658a3650cf95ab2426302a3cb80feaf7dcc329185cc7; do not edit */
#ifndef DCARC_THIRD_ORDER_INTEGRAL_KERNEL_H
#define DCARC_THIRD_ORDER_INTEGRAL_KERNEL_H

/* Internal: the control law printed from CasADi's instruction list. Not part of the API. */
#include "dcarc_third_order_integral.h"

void dcarc_third_order_integral_kernel_control(const double *t, const double *x, const double *xc, const double *theta_hat, const double *yd, double *u, double *theta_next, double *xc_next);
void dcarc_third_order_integral_kernel_xc0(const double *x0, const double *yd0, double *xc0);
void dcarc_third_order_integral_kernel_reference(const double *t, double *yd);

#endif /* DCARC_THIRD_ORDER_INTEGRAL_KERNEL_H */
