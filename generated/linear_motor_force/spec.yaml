# Linear motor with first-order force dynamics: DCARC backstepping (paper §5).
#
# The motor of linear_motor.yaml, but the force (per nominal mass) u is not
# commanded directly: a current loop makes it follow the command with a lag,
#     x1' = x2
#     x2' = -b*x2 - fc*tanh(x2/0.5) - d + u + Δ
#     u'  = -r*u + v + Δ_u          (v = r0 * command, r0 the nominal bandwidth)
# with the lag's bandwidth r unknown too. u is measured; v is the new input.
# The tool derives u_d = α_a, the backstepping partial derivatives of α_s,
# φ_α, v_s1..v_s3 and τ = φ_d ξ + φ_α z_u automatically.
name: linear_motor_force
description: Linear motor with an uncertain first-order force lag (backstepping).

plant:
  states: [x1, x2]
  input: u                  # force / nominal mass: now a measured state
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}
    fc: {min: 0.1, max: 1.0, initial: 0.5}
    d:  {min: -0.5, max: 0.5, initial: 0.0}
    r:  {min: 50.0, max: 70.0, initial: 60.0}   # force-loop bandwidth, 1/s
  dynamics: "-b*x2 - fc*tanh(x2/0.5) - d"
  delta: 0.2
  input_dynamics:
    input: v
    regressor: {r: "-u"}    # φ_u; parameters not listed enter with 0
    delta: 0.1              # δ_u ≥ |Δ_u|

reference: "0.1*sin(2*pi*0.5*t)*(1 - exp(-4*t**2))"

domain:
  x1: [-0.2, 0.2]
  x2: [-1.0, 1.0]
  u: [-40.0, 40.0]          # must contain u_d = α_a(θ̂, t) for every θ̂ in Ω_θ (and the
                            # force an initial position error calls for)
  t: [0, 10]

controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  # v_s3 = −φ_dᵀΓτ feeds Γ φ_d φ_α z_u back: backstepping needs a much smaller Γ
  # than the normal-form loop (theory §6)
  gamma: {b: 1, fc: 1, d: 5, r: 0.2}
  backstepping:
    epsilon_u: 100         # the robust term's gain is h_u²/(4ε_u) with h_u ≈ 500 here:
                           # a small ε_u asks for more than the 10 kHz loop bears
    # [55] asks for k_su ≈ 2·10^8 here (`dcarc-gen check` prints the range; it grows
    # with (∂α_s/∂ξ)²):
    # more than a 10 kHz loop bears. A constant gain the sampled loop does bear
    # is used instead; the report states that Theorem 4 is then NOT certified.
    k_su: 300
