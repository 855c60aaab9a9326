# expect: 28: controller.h_smoothing: must be > 0 with input dynamics: α_s is differentiated (backstepping, Theorem 4), and with η = 0 h has |φ_i|, which is not differentiable where φ_i = 0; leave it unset for the default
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
  u: [-12.0, 12.0]
  t: [0, 10]

controller:
  h_smoothing: 0
  law: dcarc
  sample_time: 1.0e-4
  poles: [-20]
  k_xi: 20
  epsilon: 0.02
  gamma: {a: 1, b: 1, c: 200, e: 1000}
  backstepping:
    epsilon_u: 200          # h_u reaches ~1000 here: a smaller ε_u asks for more gain
    k_su: 200               # [55] asks for far more; the report says NOT certified
