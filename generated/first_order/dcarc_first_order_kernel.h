/* generated from templates/kernel.h.j2 by dcarc-gen 0.1.0, spec sha256 54c7a7c797cd73a68bed6c8cd3abae8c4cae52cea98f023c2392118f4537d13b; do not edit */
#ifndef DCARC_FIRST_ORDER_KERNEL_H
#define DCARC_FIRST_ORDER_KERNEL_H

/* Internal: the control law printed from CasADi's instruction list. Not part of the API. */
#include "dcarc_first_order.h"

void dcarc_first_order_kernel_control(const double *t, const double *x, const double *xc, const double *theta_hat, const double *yd, double *u, double *theta_next, double *xc_next);
void dcarc_first_order_kernel_xc0(const double *x0, const double *yd0, double *xc0);
void dcarc_first_order_kernel_reference(const double *t, double *yd);

#endif /* DCARC_FIRST_ORDER_KERNEL_H */
