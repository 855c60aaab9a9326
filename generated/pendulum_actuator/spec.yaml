# A pendulum driven through a first-order actuator: a third-order,
# strict-feedback-like plant handled by DCARC backstepping (paper §5).
#     x1' = x2                                   (angle, rad)
#     x2' = -a*sin(x1) - b*x2 + u + Δ            (u: torque / inertia)
#     u'  = -c*u + e + v + Δ_u                   (actuator lag c, torque offset e)
# a (gravity/length), b (damping), c and e are unknown within their boxes.
#
# Theorem 4 is NOT CERTIFIED here, and cannot be at this sample time: its gain condition
# [55] asks for k_su ≈ 2.8·10^6, i.e. (total gain on z_u)·T ≈ 280, while the loop
# sampled at 10 kHz bears gain·T up to about 2 (`check` refuses above 2 and warns above
# 0.5). The example uses k_su = 1200 (gain·T ≈ 0.23) and `dcarc-gen check` says NOT
# CERTIFIED. The bound Theorem 4 would give, |e_1(∞)| ≤ 0.23 rad, is kept meaningful on
# the ±0.6 rad domain (not VACUOUS), and in simulation V_su stays under it from the
# default 0.024 rad initial error.
name: pendulum_actuator
description: Pendulum with an uncertain first-order actuator (n = 2 plus input dynamics).

plant:
  states: [x1, x2]
  input: u
  parameters:
    a: {min: 5.0, max: 15.0, initial: 10.0}
    b: {min: 0.1, max: 0.5, initial: 0.3}
    c: {min: 20.0, max: 30.0, initial: 25.0}
    e: {min: -1.0, max: 1.0, initial: 0.0}
  dynamics: "-a*sin(x1) - b*x2"
  delta: 0.1
  input_dynamics:
    input: v
    regressor: {c: "-u", e: 1}
    delta: 0.1

reference: "0.3*sin(t) + 0.1*sin(2.3*t)"

domain:
  x1: [-0.6, 0.6]
  x2: [-0.8, 0.8]
  u: [-20.0, 20.0]          # contains u_d = α_a (|α_a| ≤ 7 along the reference) and
                            # u(0) = α(0) ≈ -11.6, which the default initial error
                            # (0.024 rad, 2 % of the x1 domain) calls for
  t: [0, 10]

controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-20]
  k_xi: 20
  # ε is large on purpose: backstepping differentiates α_s, and ∂α_s/∂ξ = -(k_s1 + h²/(4ε))
  # enters φ_α, h_u and the disturbance that z_u must reject. ε = 0.02 made it ~225 and
  # h_u ~1000; with ε = 0.2 it stays below ~41 (h_u ≤ 275)
  epsilon: 0.2
  # Q_ξ above auto (158): P_ξ = 75 weighs e_1 in V_su more, which shrinks the guaranteed
  # |e_1| (its square is 2ε_V/(λ_V P_ξ) = 8ε_V/Q_ξ here) and lowers what [55] asks for
  # (6.5·10^6 with the automatic Q_ξ); the price is a position gain ‖B_ξᵀP_ξ‖ = 75 in α_s
  Q_xi: 3000
  # Γ of a, b (in φ_d) feeds back through v_s3 (Γ φ_d φ_α, ≤ ~190 of the z_u gain here) and
  # must stay moderate, but with the softer ξ loop they must be fast enough for e_1 to
  # converge within the 10 s no-Δ run; c, e enter only φ_u, so their rates can be fast
  # without adding gain
  gamma: {a: 20, b: 20, c: 200, e: 1000}
  backstepping:
    epsilon_u: 20           # ε_V = ε + ε_u sets the guarantee; the robust gain
                            # h_u²/(4ε_u) reaches ~950 here: a smaller ε_u asks for
                            # more than the loop bears
    # [55] asks for k_su ≈ 2.8·10^6 (`dcarc-gen check` prints the range; it grows with
    # (∂α_s/∂ξ)² and with c): see the header. k_su = 1200 makes the total gain on z_u
    # up to ~2330, gain·T ≈ 0.23 (half the warning level): fast enough that z_u follows α
    # through the transient.
    k_su: 1200
