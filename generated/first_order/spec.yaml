# First-order plant (theory §2, Theorem 2): a velocity loop with
# linear and quadratic drag and an unknown constant load,
#     x' = -a*x - c*x*abs(x) - d + u + Δ
# n = 1, so ξ = e_1 = x - x_d and there are no sliding poles to choose.
name: first_order
description: Velocity loop with linear and quadratic drag (n = 1).

plant:
  order: 1                  # one state, named x1 by default
  input: u
  parameters:
    a: {min: 0.2, max: 1.0, initial: 0.5}     # linear drag, 1/s
    c: {min: 0.0, max: 0.5}                   # quadratic drag (initial: mid-box)
    d: {min: -0.5, max: 0.5, initial: 0.0}    # load
  dynamics: "-a*x1 - c*x1*abs(x1) - d"        # |x| x is Lipschitz: δ_φ exists
  delta: "0.05 + 0.02*abs(x1)"                # δ may depend on the state

# Two frequencies keep the regressor persistently exciting, so that θ̂ converges and,
# with Δ ≡ 0, e_1 → 0 (Theorem 2) within seconds rather than minutes.
reference: "1 + 0.4*sin(2*t) + 0.3*sin(5.3*t)"

domain:
  x1: [0.0, 2.0]            # contains x_d(t) ∈ [0.3, 1.7] and the expected errors

controller:
  law: dcarc
  sample_time: 1.0e-4       # 10 kHz: (total gain)·T stays near 0.13
  k_xi: 20                  # k of Theorem 2: the error decays like e^(-k t)
  epsilon: 0.005
  robust_term: tanh         # α_s2 = -h tanh(κ h ξ / ε) [15]
  gamma: 1000               # one rate for every parameter: the robust term keeps ξ
                            # small, so adaptation needs a fast rate to act
