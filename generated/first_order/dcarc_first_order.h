/* generated from templates/dcarc.h.j2 by dcarc-gen 0.1.0, spec sha256 54c7a7c797cd73a68bed6c8cd3abae8c4cae52cea98f023c2392118f4537d13b; do not edit */
#ifndef DCARC_FIRST_ORDER_H
#define DCARC_FIRST_ORDER_H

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

#define DCARC_FIRST_ORDER_NX 1  /* measured inputs: x1 */
#define DCARC_FIRST_ORDER_NYD 2  /* reference derivatives y_d .. y_d^(1) */
#define DCARC_FIRST_ORDER_NP 3  /* parameters: a, c, d */
#define DCARC_FIRST_ORDER_NC 0  /* compensator states */
#define DCARC_FIRST_ORDER_SAMPLE_TIME 0.0001  /* seconds */

/* Status codes returned by init, step. On any error the state
 * is left unchanged (bit for bit) and *u is set to DCARC_FIRST_ORDER_SAFE_U. */
#define DCARC_FIRST_ORDER_OK 0
#define DCARC_FIRST_ORDER_ERR_NULL 1     /* a NULL pointer argument */
#define DCARC_FIRST_ORDER_ERR_INPUT 2    /* NaN or +-Inf in t, x or yd */
#define DCARC_FIRST_ORDER_ERR_NUMERIC 3  /* the law produced a non-finite u, theta_hat or xc */
#define DCARC_FIRST_ORDER_ERR_RANGE 4    /* step_k: k outside the table */
#define DCARC_FIRST_ORDER_ERR_IMPLAUSIBLE 5  /* x or yd far outside the operating domain: a sensor
                                           * fault (see the README's plausibility limits) */
#define DCARC_FIRST_ORDER_SAFE_U 0.0

/* Which design this is: the SHA-256 of the spec it was generated from. */
#define DCARC_FIRST_ORDER_SPEC_SHA256 "54c7a7c797cd73a68bed6c8cd3abae8c4cae52cea98f023c2392118f4537d13b"
#define DCARC_FIRST_ORDER_TOOL_VERSION "dcarc-gen 0.1.0"

/* All controller memory: no malloc, no globals; instances are independent. */
typedef struct {
    dcarc_real theta_hat[3];  /* parameter estimates, always inside [theta_min, theta_max] */
    dcarc_real xc[1];  /* compensator state x_c (unused: n_c = 0) */
    unsigned long steps;  /* successful steps since init */
} dcarc_first_order_state;

/* theta_hat <- initial estimate, x_c <- x_c(0) of [27] (so that xi(0) = 0). */
int dcarc_first_order_init(dcarc_first_order_state *s, const dcarc_real x0[], const dcarc_real yd0[]);

/* One sample: *u = u from (t, x, yd), then theta_hat += T*Gamma*tau clamped to the box and
 * x_c advanced by its exact zero-order-hold discretisation. */
int dcarc_first_order_step(dcarc_first_order_state *s, dcarc_real t, const dcarc_real x[],
                     const dcarc_real yd[], dcarc_real *u);

/* yd[0..NYD-1] = y_d(t), y_d'(t), ... from the spec's reference. */
void dcarc_first_order_reference(dcarc_real t, dcarc_real yd[]);

/* sizeof(dcarc_first_order_state), for bindings that allocate it themselves. */
size_t dcarc_first_order_state_size(void);

#ifdef __cplusplus
}
#endif

#endif /* DCARC_FIRST_ORDER_H */
