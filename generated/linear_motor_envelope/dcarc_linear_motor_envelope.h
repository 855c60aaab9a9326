/* generated from templates/dcarc.h.j2 by dcarc-gen 0.1.0; do not edit
 * spec sha256 af164681d5c7edb583b9163a7721ae54cef08c355e3687c0bb5e18d63c12c56a */
#ifndef DCARC_LINEAR_MOTOR_ENVELOPE_H
#define DCARC_LINEAR_MOTOR_ENVELOPE_H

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

/* Array lengths: the comments below write x[NX] for an array of DCARC_LINEAR_MOTOR_ENVELOPE_NX
 * values, and likewise NYD and NP. */
/* NX: the measured inputs x = (x1, x2) */
#define DCARC_LINEAR_MOTOR_ENVELOPE_NX 2
/* NYD: the reference and its derivatives yd = (y_d, .., y_d^(2)) */
#define DCARC_LINEAR_MOTOR_ENVELOPE_NYD 3
/* NP: the parameter estimates theta_hat = (b, fc, d) */
#define DCARC_LINEAR_MOTOR_ENVELOPE_NP 3
/* NC: the compensator states x_c */
#define DCARC_LINEAR_MOTOR_ENVELOPE_NC 0
/* the sample time T [s] */
#define DCARC_LINEAR_MOTOR_ENVELOPE_SAMPLE_TIME 0.0001
/* step_k accepts every k: the law does not depend on t, and the caller brings yd */

/* Status codes returned by init, step, step_k. On any error the state is left unchanged (bit
 * for bit) and *u (when u is not NULL) is set to DCARC_LINEAR_MOTOR_ENVELOPE_SAFE_U
 * (controller.safe_u of the spec). */
#define DCARC_LINEAR_MOTOR_ENVELOPE_OK 0  /* success */
#define DCARC_LINEAR_MOTOR_ENVELOPE_ERR_NULL 1  /* a NULL pointer argument */
#define DCARC_LINEAR_MOTOR_ENVELOPE_ERR_INPUT 2  /* NaN or +-Inf in t, x or yd */
/* the law produced a non-finite u, theta_hat or x_c */
#define DCARC_LINEAR_MOTOR_ENVELOPE_ERR_NUMERIC 3
/* step_k: k outside the table, or k*T outside the time window that the guarantee covers */
#define DCARC_LINEAR_MOTOR_ENVELOPE_ERR_RANGE 4
/* x or yd outside the plausibility limits of the README: a sensor fault */
#define DCARC_LINEAR_MOTOR_ENVELOPE_ERR_IMPLAUSIBLE 5
/* the state was never accepted by init (e.g. a zero-filled struct) */
#define DCARC_LINEAR_MOTOR_ENVELOPE_ERR_UNINIT 6
#define DCARC_LINEAR_MOTOR_ENVELOPE_SAFE_U 0.0  /* *u after any error */
/* 1: *u after an error is the last OK command */
#define DCARC_LINEAR_MOTOR_ENVELOPE_SAFE_U_HOLD 0

/* Flags of the last accepted init, step or step_k (s->flags; s->flags_seen collects them since
 * init). They do not change the status: the call returned OK, but the guarantee of the README
 * does not cover it. */
/* x outside the operating domain of the spec: the certificate does not cover this state */
#define DCARC_LINEAR_MOTOR_ENVELOPE_FLAG_OUT_OF_DOMAIN 1u
/* step: t outside the time window that the certificate covers */
#define DCARC_LINEAR_MOTOR_ENVELOPE_FLAG_OUT_OF_TIME 2u
/* u at +-u_limit: the certificate assumes the limit is never reached */
#define DCARC_LINEAR_MOTOR_ENVELOPE_FLAG_SATURATED 4u
/* yd outside the reference envelope of the spec: the certificate does not cover this trajectory */
#define DCARC_LINEAR_MOTOR_ENVELOPE_FLAG_OUT_OF_ENVELOPE 8u

/* Which design this is: the SHA-256 of the spec it was generated from. */
#define DCARC_LINEAR_MOTOR_ENVELOPE_SPEC_SHA256 \
    "af164681d5c7edb583b9163a7721ae54cef08c355e3687c0bb5e18d63c12c56a"
#define DCARC_LINEAR_MOTOR_ENVELOPE_TOOL_VERSION "dcarc-gen 0.1.0"

#ifdef DCARC_DIAG
/* What the law computed in the last OK step or step_k: s->diag, only when DCARC_DIAG is defined
 * (for debugging; off by default, the hot path then computes none of it). Define it alike for
 * every file that includes this header: it changes the size of the state struct. */
typedef struct {
    dcarc_real tau[3];          /* adaptation function tau of [33] */
    dcarc_real xi;              /* switching function xi of [25] */
    dcarc_real x_xi;            /* x_xi: the filtered errors of G_xi */
    dcarc_real alpha_a;         /* model compensation alpha_a [33] */
    dcarc_real alpha_s1;        /* linear robust feedback -k_s1 xi */
    dcarc_real alpha_s2;        /* nonlinear robust feedback alpha_s2 [36] */
    dcarc_real k_s1;            /* the gain k_s1 used */
    dcarc_real k_s1_required;   /* the gain [34] asks for at this x */
    dcarc_real h;               /* h of [14] */
    dcarc_real gain_total;      /* total gain on xi */
    dcarc_real phi_d[3];        /* regressor phi(x_d) */
    dcarc_real phi_x[3];        /* regressor phi(x) */
} dcarc_linear_motor_envelope_diag;
#endif

/* All controller memory: no malloc, no globals; instances are independent. Only init makes a
 * state valid: step and step_k refuse a state that init never accepted
 * (DCARC_LINEAR_MOTOR_ENVELOPE_ERR_UNINIT, detected by the magic value init writes, so a
 * zero-filled struct is refused); a struct of uninitialised memory (garbage) is undefined
 * behaviour. */
typedef struct {
    dcarc_real theta_hat[3];  /* parameter estimates, always in [theta_min, theta_max] */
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
    dcarc_linear_motor_envelope_diag diag;  /* the law at the last OK step */
#endif
} dcarc_linear_motor_envelope_state;

/* Initialise: theta_hat <- its initial estimate, x_c <- x_c(0) of [27] (so that xi(0) = 0). x0
 * and yd0 are checked like the inputs of step (NaN/Inf, plausibility limits); a refused call
 * leaves the state as it was (a state init never accepted stays refused by step).
 *   s         out: the state
 *   x0[NX]    the first measurement of x
 *   yd0[NYD]  the reference and its derivatives at the first sample
 * Returns DCARC_LINEAR_MOTOR_ENVELOPE_OK, DCARC_LINEAR_MOTOR_ENVELOPE_ERR_NULL,
 * DCARC_LINEAR_MOTOR_ENVELOPE_ERR_INPUT, DCARC_LINEAR_MOTOR_ENVELOPE_ERR_NUMERIC,
 * DCARC_LINEAR_MOTOR_ENVELOPE_ERR_IMPLAUSIBLE. */
int dcarc_linear_motor_envelope_init(dcarc_linear_motor_envelope_state *s, const dcarc_real x0[],
                                     const dcarc_real yd0[]);

/* One sample at a time t that the caller brings: *u = u from (t, x, yd), then theta_hat +=
 * T*Gamma*tau clamped to the box and x_c advanced by its exact zero-order-hold discretisation.
 * A double t keeps 53 bits (ulp(t) = 2^-52 t, 1.16e-10 s after one week); a double t += T
 * accumulates the rounding of each addition and stops advancing at t = 1.09951e+12 s (1.27e+07
 * days). For a sample clock, call step_k with the sample count instead.
 *   s        in/out: the state, from init
 *   t        the time of the sample [s]
 *   x[NX]    the measured x
 *   yd[NYD]  y_d and its derivatives at t, from the caller's trajectory (inside the envelope of
 *             the README)
 *   u        out: the control; the safe value on any error
 * Returns DCARC_LINEAR_MOTOR_ENVELOPE_OK, DCARC_LINEAR_MOTOR_ENVELOPE_ERR_NULL,
 * DCARC_LINEAR_MOTOR_ENVELOPE_ERR_INPUT, DCARC_LINEAR_MOTOR_ENVELOPE_ERR_NUMERIC,
 * DCARC_LINEAR_MOTOR_ENVELOPE_ERR_IMPLAUSIBLE, DCARC_LINEAR_MOTOR_ENVELOPE_ERR_UNINIT. */
int dcarc_linear_motor_envelope_step(dcarc_linear_motor_envelope_state *s, dcarc_real t,
                                     const dcarc_real x[], const dcarc_real yd[], dcarc_real *u);

/* step at sample k, t = k*T computed from the integer k (no rounding accumulates), with the
 * caller's y_d and its derivatives (as step). The law does not depend on t: the guarantee
 * covers every k, for trajectories inside the envelope; outside it step_k raises
 * FLAG_OUT_OF_ENVELOPE.
 *   s        in/out: the state, from init
 *   k        the sample count, t = k*T (every uint64_t)
 *   x[NX]    the measured x
 *   yd[NYD]  y_d and its derivatives at t = k*T
 *   u        out: the control; the safe value on any error
 * Returns DCARC_LINEAR_MOTOR_ENVELOPE_OK, DCARC_LINEAR_MOTOR_ENVELOPE_ERR_NULL,
 * DCARC_LINEAR_MOTOR_ENVELOPE_ERR_INPUT, DCARC_LINEAR_MOTOR_ENVELOPE_ERR_NUMERIC,
 * DCARC_LINEAR_MOTOR_ENVELOPE_ERR_RANGE, DCARC_LINEAR_MOTOR_ENVELOPE_ERR_IMPLAUSIBLE,
 * DCARC_LINEAR_MOTOR_ENVELOPE_ERR_UNINIT. */
int dcarc_linear_motor_envelope_step_k(dcarc_linear_motor_envelope_state *s, uint64_t k,
                                       const dcarc_real x[], const dcarc_real yd[], dcarc_real *u);

/* 1 when the x of the last accepted init, step or step_k lay outside the operating domain of
 * the spec, or step's t outside the time window the guarantee covers (FLAG_OUT_OF_DOMAIN,
 * FLAG_OUT_OF_TIME, or yd outside the envelope, FLAG_OUT_OF_ENVELOPE): the call returned OK,
 * but the guarantee does not hold there. 0 otherwise, and for NULL or a state init never
 * accepted.
 *   s  the state */
int dcarc_linear_motor_envelope_out_of_domain(const dcarc_linear_motor_envelope_state *s);

/* sizeof(dcarc_linear_motor_envelope_state), for bindings that allocate it themselves. */
size_t dcarc_linear_motor_envelope_state_size(void);

#ifdef __cplusplus
}
#endif

#endif /* DCARC_LINEAR_MOTOR_ENVELOPE_H */
