# expect: 16: plant.input_dynamics.regressor.c: ∂(φ_uᵀθ)/∂u is unbounded over the domain (division by zero or a log/sqrt of a non-positive value?); shrink the domain or give delta_phi_u explicitly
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
    regressor: {c: "-sqrt(u + 20)", e: 1}
    delta: 0.1

reference: "0.3*sin(t) + 0.1*sin(2.3*t)"

domain:
  x1: [-0.6, 0.6]
  x2: [-0.8, 0.8]
  u: [-20.0, 20.0]          # contains u_d = α_a (|α_a| ≤ 7 along the reference) and
  t: [0, 10]

controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-20]
  k_xi: 20
  epsilon: 0.2
  Q_xi: 3000
  gamma: {a: 20, b: 20, c: 200, e: 1000}
  backstepping:
    epsilon_u: 20           # ε_V = ε + ε_u sets the guarantee; the robust gain
    k_su: 1200
