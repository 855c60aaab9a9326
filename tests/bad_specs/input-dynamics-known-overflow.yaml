# expect: 24: plant.input_dynamics.known: the expression is not finite somewhere in the operating domain (overflow, division by zero, log or sqrt of a negative value?)
# A pendulum driven through a first-order actuator: a third-order,
# strict-feedback-like plant handled by DCARC backstepping (paper §5).
#     x1' = x2                                   (angle, rad)
#     x2' = -a*sin(x1) - b*x2 + u + Δ            (u: torque / inertia)
#     u'  = -c*u + e + v + Δ_u                   (actuator lag c, torque offset e)
# a (gravity/length), b (damping), c and e are unknown within their boxes.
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
    known: "exp(exp(exp(exp(10*x2))))"

reference: "0.3*sin(t) + 0.1*sin(2.3*t)"

domain:
  x1: [-0.6, 0.6]
  x2: [-0.8, 0.8]
  u: [-12.0, 12.0]
  t: [0, 10]

controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-20]
  k_xi: 20
  epsilon: 0.02
  # Γ of a, b (in φ_d) feeds back through v_s3 and must stay small; c, e enter only
  # φ_u, so their rates can be fast without adding gain
  gamma: {a: 1, b: 1, c: 200, e: 1000}
  backstepping:
    epsilon_u: 200          # h_u reaches ~1000 here: a smaller ε_u asks for more gain
                            # than the 10 kHz loop bears (and the bound ε_V/λ_V grows)
    k_su: 200               # [55] asks for far more; the report says NOT certified
