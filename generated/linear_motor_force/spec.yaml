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
#
# Theorem 4 is NOT CERTIFIED here, and cannot be at this sample time: its gain condition
# [55] asks for k_su ≈ 2·10^8, i.e. (total gain on z_u)·T ≈ 2·10^4, while the loop
# sampled at 10 kHz bears gain·T up to about 2 (`check` refuses above 2 and warns above
# 0.5). The example uses k_su = 1000 (gain·T ≈ 0.21) and `dcarc-gen check` says NOT
# CERTIFIED. The bound Theorem 4 would give, |e_1(∞)| ≤ 0.10 m, is kept meaningful on
# the ±0.2 m domain (not VACUOUS); in simulation V_su stays under it only from small
# initial errors (see `scenarios`).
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
  # λ_V = min{(λ_min(Q_ξ) − k_0 − 2d_2)/λ_max(P_ξ), 2(k_ξ − d_ξ), 2g_u} [56] is 20 with
  # k_ξ = 20 as with 40 (the pole binds it); the smaller k_ξ keeps ∂α_s/∂ξ, hence h_u and
  # the disturbance r·α_s that z_u must reject, small
  k_xi: 20
  epsilon: 0.01
  # Q_ξ above auto (1431): P_ξ = 375 weighs e_1 in V_su more, which shrinks the guaranteed
  # |e_1| (its square is 2ε_V/(λ_V P_ξ) = 8ε_V/Q_ξ here) and lowers k_s1 (its term
  # δ_x²/(2k_0) = δ_x²/Q_ξ); the price is a position gain ‖B_ξᵀP_ξ‖ = 375 in α_s
  Q_xi: 30000
  # v_s3 = −φ_dᵀΓτ feeds Γ φ_d φ_α z_u back: backstepping needs a much smaller Γ
  # than the normal-form loop (theory §6)
  gamma: {b: 0.25, fc: 0.25, d: 1.25, r: 0.05}   # the adaptation feedback on z_u ∝ Γ
  backstepping:
    epsilon_u: 50          # ε_V = ε + ε_u sets the guarantee; the robust gain
                           # h_u²/(4ε_u), h_u ≤ 414, reaches ~860: a smaller ε_u asks
                           # for more than the loop bears
    # [55] asks for k_su ≈ 2·10^8 (`dcarc-gen check` prints the range; it grows with
    # (∂α_s/∂ξ)² and with r): see the header. k_su = 1000 makes the total gain on z_u
    # up to ~2100, gain·T ≈ 0.21 (half the warning level): fast enough that z_u follows α
    # through the transient.
    k_su: 1000

# Below [55], V_su stays under the Theorem 4 bound only for small initial errors: the
# uncompensated force-lag term r·(u − u_d) ≈ r·α_s drives z_u in proportion to the initial
# error, while the bound grows only like ε_V·t. A 2 mm start keeps V_su/bound near 0.6; the
# default 8 mm (2 % of the x1 domain) exceeds it. The scenarios below are the pair that
# `dcarc-gen simulate` runs for a spec without them, with the smaller initial error.
scenarios:
  - name: nominal
    theta: random
    delta: random
    initial_error: 0.002
    duration: 2.0
    seed: 1
  - name: no-delta
    theta: random
    delta: 0.0
    initial_error: 0.002
    duration: 10.0
    seed: 2
