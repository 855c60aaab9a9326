# Third-order plant with an integral compensator (theory §3, [24]).
#
# A positioning axis commanded in jerk: x1 position, x2 velocity,
# x3 acceleration (x2 = x1', x3 = x2'),
#     x3' = -a*x3 - b*x2 - g*sin(x1) + u + Δ
# The integral compensator ẋ_c = e_1 adds ∫e_1 to the switching function [25]
# and removes a residual steady-state error that the robust term leaves.
name: third_order_integral
description: Third-order axis (jerk input) with integral action.

plant:
  states: [x1, x2, x3]
  input: u
  parameters:
    a: {min: 1.0, max: 4.0, initial: 2.0}
    b: {min: 0.0, max: 2.0, initial: 1.0}
    g: {min: -1.0, max: 1.0, initial: 0.0}
  dynamics: "-a*x3 - b*x2 - g*sin(x1)"
  delta: 0.1

reference: "0.5*sin(t) - 0.2*cos(2*t)"

domain:
  x1: [-1.0, 1.0]
  x2: [-1.5, 1.5]
  x3: [-4.0, 4.0]           # y_d'' stays within ±1.3, but a position error e0 becomes an
                            # acceleration of order e0·|p|²: the default 0.04 (2 % of the x1
                            # domain) reaches |x3| ≈ 2.7 in the first 30 ms
  t: [0, 20]

controller:
  law: dcarc
  sample_time: 1.0e-4
  # G_ξ has n - 1 + n_c = 3 poles; l_1, l_2 and the integral gain C_c follow.
  poles: [-15, -20, -25]
  compensator: integral     # A_c = 0, B_c = 1 up to the state scaling chosen
                            # to maximise λ_V (realisation: auto, theory §6)
  k_xi: 30
  epsilon: 0.01
  gamma: {a: 20, b: 20, g: 20}
