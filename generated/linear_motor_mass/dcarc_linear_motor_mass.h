/* generated from templates/dcarc.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 c6365a38e7053fb8255fd4bc41f4033d04c135a14b0f9d095ada2d064a7e2a83 */
#ifndef DCARC_LINEAR_MOTOR_MASS_H
#define DCARC_LINEAR_MOTOR_MASS_H

#include <stddef.h>
#include <stdint.h>

/* Fast math (-ffast-math, -ffinite-math-only, or any flag that defines __FAST_MATH__ or
 * __FINITE_MATH_ONLY__ = 1) lets the compiler assume that no value is NaN or Inf: it then
 * deletes every isfinite check of init and step, and a faulty sensor (NaN, Inf) reaches the
 * law, x_c and theta_hat. Build this controller without it. Defining DCARC_ALLOW_FAST_MATH
 * builds anyway, at the cost of those checks. */
#if (defined(__FAST_MATH__) || (defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__)) && \
    !defined(DCARC_ALLOW_FAST_MATH)
#error "fast math removes the NaN/Inf checks of init and step: build without -ffast-math " \
    "(and -ffinite-math-only), or define DCARC_ALLOW_FAST_MATH to accept that"
#endif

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

/* Array lengths: the comments below write x[NX] for an array of DCARC_LINEAR_MOTOR_MASS_NX
 * values, and likewise NYD and NP. */
/* NX: the measured inputs x = (x1, x2) */
#define DCARC_LINEAR_MOTOR_MASS_NX 2
/* NYD: the reference and its derivatives yd = (y_d, .., y_d^(2)) */
#define DCARC_LINEAR_MOTOR_MASS_NYD 3
/* NP: the parameter estimates theta_hat = (M (the inertia theta_0, theta_hat[0]; its regressor
 * is -y_d^(n)), B, Asc, Ars, Arc, d) */
#define DCARC_LINEAR_MOTOR_MASS_NP 6
/* NC: the compensator states x_c */
#define DCARC_LINEAR_MOTOR_MASS_NC 0
/* the sample time T [s] */
#define DCARC_LINEAR_MOTOR_MASS_SAMPLE_TIME 0.0005
/* the samples step_k accepts, k*T in the time window [0, 10] that the guarantee covers (the
 * reference declares no period) */
#define DCARC_LINEAR_MOTOR_MASS_K_FIRST UINT64_C(0)
#define DCARC_LINEAR_MOTOR_MASS_K_LAST UINT64_C(20000)

/* Status codes returned by init, step, step_k. On any error the state is left unchanged (bit
 * for bit) and *u (when u is not NULL) is set to DCARC_LINEAR_MOTOR_MASS_SAFE_U
 * (controller.safe_u of the spec). */
#define DCARC_LINEAR_MOTOR_MASS_OK 0  /* success */
#define DCARC_LINEAR_MOTOR_MASS_ERR_NULL 1  /* a NULL pointer argument */
#define DCARC_LINEAR_MOTOR_MASS_ERR_INPUT 2  /* NaN or +-Inf in t, x or yd */
/* the law produced a non-finite u, theta_hat or x_c */
#define DCARC_LINEAR_MOTOR_MASS_ERR_NUMERIC 3
/* step_k: k outside the table, or k*T outside the time window that the guarantee covers */
#define DCARC_LINEAR_MOTOR_MASS_ERR_RANGE 4
/* x or yd outside the plausibility limits of the README: a sensor fault */
#define DCARC_LINEAR_MOTOR_MASS_ERR_IMPLAUSIBLE 5
/* the state was never accepted by init (e.g. a zero-filled struct) */
#define DCARC_LINEAR_MOTOR_MASS_ERR_UNINIT 6
#define DCARC_LINEAR_MOTOR_MASS_SAFE_U 0.0  /* *u after any error */
#define DCARC_LINEAR_MOTOR_MASS_SAFE_U_HOLD 0  /* 1: *u after an error is the last OK command */

/* Flags of the last accepted init, step or step_k (s->flags; s->flags_seen collects them since
 * init). They do not change the status: the call returned OK, but the guarantee of the README
 * does not cover it. */
/* x outside the operating domain of the spec: the certificate does not cover this state */
#define DCARC_LINEAR_MOTOR_MASS_FLAG_OUT_OF_DOMAIN 1u
/* step: t outside the time window that the certificate covers */
#define DCARC_LINEAR_MOTOR_MASS_FLAG_OUT_OF_TIME 2u
/* u at +-u_limit: the certificate assumes the limit is never reached */
#define DCARC_LINEAR_MOTOR_MASS_FLAG_SATURATED 4u

/* Which design this is: the SHA-256 of the spec it was generated from. */
#define DCARC_LINEAR_MOTOR_MASS_SPEC_SHA256 \
    "c6365a38e7053fb8255fd4bc41f4033d04c135a14b0f9d095ada2d064a7e2a83"
#define DCARC_LINEAR_MOTOR_MASS_TOOL_VERSION "dcarc-gen 0.1.0"

#ifdef DCARC_DIAG
/* What the law computed in the last OK step or step_k: s->diag, only when DCARC_DIAG is defined
 * (for debugging; off by default, the hot path then computes none of it). Define it alike for
 * every file that includes this header: it changes the size of the state struct. */
typedef struct {
    dcarc_real tau[6];          /* adaptation function tau of [33] */
    dcarc_real xi;              /* switching function xi of [25] */
    dcarc_real x_xi;            /* x_xi: the filtered errors of G_xi */
    dcarc_real alpha_a;         /* model compensation alpha_a [33] */
    dcarc_real alpha_s1;        /* linear robust feedback -k_s1 xi */
    dcarc_real alpha_s2;        /* nonlinear robust feedback alpha_s2 [36] */
    dcarc_real k_s1;            /* the gain k_s1 used */
    dcarc_real k_s1_required;   /* the gain [34] asks for at this x */
    dcarc_real h;               /* h of [14] */
    dcarc_real gain_total;      /* total gain on xi */
    dcarc_real phi_d[6];        /* regressor phi(x_d) */
    dcarc_real phi_x[5];        /* regressor phi(x) */
} dcarc_linear_motor_mass_diag;
#endif

/* All controller memory: no malloc, no globals; instances are independent. Only init makes a
 * state valid: step and step_k refuse a state that init never accepted
 * (DCARC_LINEAR_MOTOR_MASS_ERR_UNINIT, detected by the magic value init writes, so a
 * zero-filled struct is refused); a struct of uninitialised memory (garbage) is undefined
 * behaviour. */
typedef struct {
    dcarc_real theta_hat[6];  /* parameter estimates, always in [theta_min, theta_max] */
    dcarc_real xc[1];  /* compensator state x_c (unused: n_c = 0) */
    dcarc_real u_last;  /* the command of the last OK step (SAFE_U after init) */
    dcarc_real x_last[2];  /* x of the last OK step (the rate plausibility check) */
    dcarc_real t_last;  /* t of the last OK step */
    unsigned long steps;  /* successful steps since init */
    uint64_t k_last;  /* k of the last OK step_k */
    uint32_t magic;  /* written by init: the state is valid */
    uint32_t flags;  /* the FLAG_* bits of the last accepted call */
    uint32_t flags_seen;  /* every flag raised since init */
    uint32_t last_api;  /* 0 after init, 1 after an OK step, 2 after an OK step_k; set it
                           to 0 to accept the next sample without the rate check */
#ifdef DCARC_DIAG
    dcarc_linear_motor_mass_diag diag;  /* the law at the last OK step */
#endif
} dcarc_linear_motor_mass_state;

/* Initialise: theta_hat <- its initial estimate, x_c <- x_c(0) of [27] (so that xi(0) = 0). x0
 * and yd0 are checked like the inputs of step (NaN/Inf, plausibility limits); a refused call
 * leaves the state as it was (a state init never accepted stays refused by step).
 *   s         out: the state
 *   x0[NX]    the first measurement of x
 *   yd0[NYD]  the reference and its derivatives at the first sample
 * Returns DCARC_LINEAR_MOTOR_MASS_OK, DCARC_LINEAR_MOTOR_MASS_ERR_NULL,
 * DCARC_LINEAR_MOTOR_MASS_ERR_INPUT, DCARC_LINEAR_MOTOR_MASS_ERR_NUMERIC,
 * DCARC_LINEAR_MOTOR_MASS_ERR_IMPLAUSIBLE. */
int dcarc_linear_motor_mass_init(dcarc_linear_motor_mass_state *s, const dcarc_real x0[],
                                 const dcarc_real yd0[]);

/* One sample at a time t that the caller brings: *u = u from (t, x, yd), then theta_hat +=
 * T*Gamma*tau clamped to the box and x_c advanced by its exact zero-order-hold discretisation.
 * A double t keeps 53 bits (ulp(t) = 2^-52 t, 1.16e-10 s after one week); a double t += T
 * accumulates the rounding of each addition and stops advancing at t = 8.79609e+12 s (1.02e+08
 * days). For a sample clock, call step_k with the sample count instead.
 *   s        in/out: the state, from init
 *   t        the time of the sample [s]
 *   x[NX]    the measured x
 *   yd[NYD]  the reference and its derivatives at t (see reference)
 *   u        out: the control; the safe value on any error
 * Returns DCARC_LINEAR_MOTOR_MASS_OK, DCARC_LINEAR_MOTOR_MASS_ERR_NULL,
 * DCARC_LINEAR_MOTOR_MASS_ERR_INPUT, DCARC_LINEAR_MOTOR_MASS_ERR_NUMERIC,
 * DCARC_LINEAR_MOTOR_MASS_ERR_IMPLAUSIBLE, DCARC_LINEAR_MOTOR_MASS_ERR_UNINIT. */
int dcarc_linear_motor_mass_step(dcarc_linear_motor_mass_state *s, dcarc_real t,
                                 const dcarc_real x[], const dcarc_real yd[], dcarc_real *u);

/* step at sample k: y_d and its derivatives at t = k*T, computed from the integer k (no
 * rounding accumulates). The guarantee covers the time window [0, 10] only (the reference
 * declares no period, see reference.period in the spec format): past it, step_k returns
 * DCARC_LINEAR_MOTOR_MASS_ERR_RANGE.
 *   s      in/out: the state, from init
 *   k      the sample count, DCARC_LINEAR_MOTOR_MASS_K_FIRST .. DCARC_LINEAR_MOTOR_MASS_K_LAST
 *   x[NX]  the measured x
 *   u      out: the control; the safe value on any error
 * Returns DCARC_LINEAR_MOTOR_MASS_OK, DCARC_LINEAR_MOTOR_MASS_ERR_NULL,
 * DCARC_LINEAR_MOTOR_MASS_ERR_INPUT, DCARC_LINEAR_MOTOR_MASS_ERR_NUMERIC,
 * DCARC_LINEAR_MOTOR_MASS_ERR_RANGE, DCARC_LINEAR_MOTOR_MASS_ERR_IMPLAUSIBLE,
 * DCARC_LINEAR_MOTOR_MASS_ERR_UNINIT. */
int dcarc_linear_motor_mass_step_k(dcarc_linear_motor_mass_state *s, uint64_t k,
                                   const dcarc_real x[], dcarc_real *u);

/* The spec's reference and its derivatives at t (nothing is written when yd is NULL).
 *   t        the time [s]
 *   yd[NYD]  out: y_d(t), y_d'(t), .. */
void dcarc_linear_motor_mass_reference(dcarc_real t, dcarc_real yd[]);

/* 1 when the x of the last accepted init, step or step_k lay outside the operating domain of
 * the spec, or step's t outside the time window the guarantee covers (FLAG_OUT_OF_DOMAIN,
 * FLAG_OUT_OF_TIME): the call returned OK, but the guarantee does not hold there. 0 otherwise,
 * and for NULL or a state init never accepted.
 *   s  the state */
int dcarc_linear_motor_mass_out_of_domain(const dcarc_linear_motor_mass_state *s);

/* sizeof(dcarc_linear_motor_mass_state), for bindings that allocate it themselves. */
size_t dcarc_linear_motor_mass_state_size(void);

#ifdef __cplusplus
}
#endif

#endif /* DCARC_LINEAR_MOTOR_MASS_H */
