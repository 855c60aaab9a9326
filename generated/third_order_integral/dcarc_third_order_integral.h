/* generated from templates/dcarc.h.j2 by dcarc-gen 0.1.0, spec sha256 2b210bb89e386e41f0ed658a3650cf95ab2426302a3cb80feaf7dcc329185cc7; do not edit */
#ifndef DCARC_THIRD_ORDER_INTEGRAL_H
#define DCARC_THIRD_ORDER_INTEGRAL_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

/* dcarc_real is double in this build (--precision double). Headers of several
 * controllers can be included together when they share the precision. */
#if defined(DCARC_REAL_IS_FLOAT)
#error "dcarc_real is already defined as another type by a controller of the other precision"
#endif
#ifndef DCARC_REAL_IS_DOUBLE
#define DCARC_REAL_IS_DOUBLE 1
typedef double dcarc_real;
#endif

#define DCARC_THIRD_ORDER_INTEGRAL_NX 3  /* measured inputs: x1, x2, x3 */
#define DCARC_THIRD_ORDER_INTEGRAL_NYD 4  /* reference derivatives y_d .. y_d^(3) */
#define DCARC_THIRD_ORDER_INTEGRAL_NP 3  /* parameters: a, b, g */
#define DCARC_THIRD_ORDER_INTEGRAL_NC 1  /* compensator states */
#define DCARC_THIRD_ORDER_INTEGRAL_SAMPLE_TIME 0.0001  /* seconds */

/* Status codes returned by init, step. On any error the state
 * is left unchanged (bit for bit) and *u is set to DCARC_THIRD_ORDER_INTEGRAL_SAFE_U. */
#define DCARC_THIRD_ORDER_INTEGRAL_OK 0
#define DCARC_THIRD_ORDER_INTEGRAL_ERR_NULL 1     /* a NULL pointer argument */
#define DCARC_THIRD_ORDER_INTEGRAL_ERR_INPUT 2    /* NaN or +-Inf in t, x or yd */
#define DCARC_THIRD_ORDER_INTEGRAL_ERR_NUMERIC 3  /* the law produced a non-finite u, theta_hat or xc */
#define DCARC_THIRD_ORDER_INTEGRAL_ERR_RANGE 4    /* step_k: k outside the table */
#define DCARC_THIRD_ORDER_INTEGRAL_ERR_IMPLAUSIBLE 5  /* x or yd far outside the operating domain: a sensor
                                           * fault (see the README's plausibility limits) */
#define DCARC_THIRD_ORDER_INTEGRAL_SAFE_U 0.0

/* Which design this is: the SHA-256 of the spec it was generated from. */
#define DCARC_THIRD_ORDER_INTEGRAL_SPEC_SHA256 "2b210bb89e386e41f0ed658a3650cf95ab2426302a3cb80feaf7dcc329185cc7"
#define DCARC_THIRD_ORDER_INTEGRAL_TOOL_VERSION "dcarc-gen 0.1.0"

/* All controller memory: no malloc, no globals; instances are independent. */
typedef struct {
    dcarc_real theta_hat[3];  /* parameter estimates, always inside [theta_min, theta_max] */
    dcarc_real xc[1];  /* compensator state x_c */
    unsigned long steps;  /* successful steps since init */
} dcarc_third_order_integral_state;

/* theta_hat <- initial estimate, x_c <- x_c(0) of [27] (so that xi(0) = 0). */
int dcarc_third_order_integral_init(dcarc_third_order_integral_state *s, const dcarc_real x0[], const dcarc_real yd0[]);

/* One sample: *u = u from (t, x, yd), then theta_hat += T*Gamma*tau clamped to the box and
 * x_c advanced by its exact zero-order-hold discretisation. */
int dcarc_third_order_integral_step(dcarc_third_order_integral_state *s, dcarc_real t, const dcarc_real x[],
                     const dcarc_real yd[], dcarc_real *u);

/* yd[0..NYD-1] = y_d(t), y_d'(t), ... from the spec's reference. */
void dcarc_third_order_integral_reference(dcarc_real t, dcarc_real yd[]);

/* sizeof(dcarc_third_order_integral_state), for bindings that allocate it themselves. */
size_t dcarc_third_order_integral_state_size(void);

#ifdef __cplusplus
}
#endif

#endif /* DCARC_THIRD_ORDER_INTEGRAL_H */
