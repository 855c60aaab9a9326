# Linear motor, position tracking (second order, normal form [22]).
#
# Newton's law divided by the nominal mass M0 (so that u is the commanded
# acceleration F/M0):
#     x1' = x2                                  (position, m)
#     x2' = -b*x2 - fc*tanh(x2/0.5) - d + u + Δ (velocity, m/s)
# with viscous friction b, a smooth Coulomb friction fc*tanh(v/0.5) and an
# unknown constant load d, all unknown within the boxes below. Δ collects the
# modelling error (ripple, unmodelled friction), bounded by `delta`.
#
# A sharp friction model (tanh(x2/0.01)) would make the Lipschitz bound δ_φ
# of [23], hence k_s1 of [34], about 50 times larger: the sampled loop could
# not bear it. `dcarc-gen check` reports that.
name: linear_motor
description: Linear motor with viscous and smooth Coulomb friction and a constant load.

plant:
  states: [x1, x2]          # x1 = position, x2 = velocity (x2 = x1')
  input: u                  # commanded acceleration (force / nominal mass)
  parameters:               # θ with its box Ω_θ [2] and initial estimate θ̂(0)
    b:  {min: 0.5, max: 2.0, initial: 1.0}     # viscous friction / mass, 1/s
    fc: {min: 0.1, max: 1.0, initial: 0.5}     # Coulomb friction / mass, m/s²
    d:  {min: -1.0, max: 1.0, initial: 0.0}    # constant load / mass, m/s²
  # f(x, θ, t), linear in θ: the regressor φ = ∂f/∂θ is extracted by the tool.
  dynamics: "-b*x2 - fc*tanh(x2/0.5) - d"
  delta: 0.2                # δ ≥ |Δ(x, t)|, m/s²

# Desired position y_d(t); the tool differentiates it symbolically.
reference: "0.1*sin(2*pi*0.5*t)*(1 - exp(-4*t**2))"

# Operating domain: the box where the bounds (δ_φ auto, gain ranges) hold.
# It must contain the reference trajectory and the expected tracking errors.
domain:
  x1: [-0.2, 0.2]
  x2: [-1.0, 1.0]
  t: [0, 10]

controller:
  law: dcarc                # desired compensation [33]
  sample_time: 1.0e-4       # 10 kHz
  poles: [-40]              # G_ξ(s) = 1/(s + l1): n - 1 + n_c = 1 pole
  k_xi: 40                  # guaranteed decay rate of ξ (k_ξ of [34])
  epsilon: 0.01             # robust-term accuracy ε of [35]
  robust_term: quadratic    # α_s2 = -h² ξ / (4ε) [36]
  gamma: {b: 500, fc: 500, d: 2000}   # adaptation rates Γ: fast enough that θ̂ acts within
                                      # seconds although the robust term keeps ξ small
  k_s1: auto                # the smallest gain [34] allows, as a function of x
  delta_phi: auto           # interval bound of |∂(φᵀθ)/∂x_i| over domain × Ω_θ
