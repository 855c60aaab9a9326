# Linear motor of linear_motor.yaml, designed for a trajectory envelope instead of
# one reference expression (spec format: reference.envelope; theory §9).
#
# The firmware's planner produces the trajectory: the controller is certified for
# any y_d(t) whose position, velocity and acceleration stay inside the envelope
# below (y_d, y_d', y_d''), at every t (the plant does not depend on t: step_k
# accepts every k; domain.t is the window the scenarios run in). The generated step and
# step_k take y_d and its derivatives as inputs; a yd outside the envelope raises
# FLAG_OUT_OF_ENVELOPE, one far outside (sensor_margin times) is refused.
#
# linear_motor.yaml's reference 0.1 sin(πt)(1 − exp(−4t²)) reaches |y_d'| = 0.32 m/s
# and |y_d''| = 1.3 m/s²; the envelope admits the same motion three times faster
# (scenario "fast": |y_d'| = 0.95, |y_d''| = 12), and more.
name: linear_motor_envelope
description: Linear motor of linear_motor.yaml, certified for any trajectory inside an envelope.

plant:
  states: [x1, x2]          # x1 = position, x2 = velocity (x2 = x1')
  input: u                  # commanded acceleration (force / nominal mass)
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}     # viscous friction / mass, 1/s
    fc: {min: 0.1, max: 1.0, initial: 0.5}     # Coulomb friction / mass, m/s²
    d:  {min: -1.0, max: 1.0, initial: 0.0}    # constant load / mass, m/s²
  dynamics: "-b*x2 - fc*tanh(x2/0.5) - d"
  delta: 0.2                # δ ≥ |Δ(x, t)|, m/s²

# Bounds of y_d, y_d', y_d'' (n + 1 = 3 intervals): the design takes δ_φ, h, k_s1,
# the gain ranges and the plausibility limits over this box.
reference:
  envelope:
    - [-0.15, 0.15]         # y_d   (m), inside the domain of x1
    - [-1.2, 1.2]           # y_d'  (m/s), inside the domain of x2
    - [-15, 15]             # y_d'' (m/s²)

domain:
  x1: [-0.2, 0.2]
  x2: [-1.5, 1.5]
  t: [0, 10]

controller:
  law: dcarc
  sample_time: 1.0e-4       # 10 kHz
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  robust_term: quadratic
  gamma: {b: 500, fc: 500, d: 2000}
  k_s1: auto
  delta_phi: auto

# An envelope spec's scenarios bring their own trajectories (checked to stay inside).
scenarios:
  - name: fast              # linear_motor.yaml's reference, three times faster
    reference: "0.1*sin(2*pi*1.5*t)*(1 - exp(-36*t**2))"
    theta: random
    delta: random
    initial_error: 0.004
    duration: 2.0
    seed: 1
  - name: point-to-point    # a smooth move of 0.14 m around t = 0.5 s and back at t = 1.5 s
    reference: "0.07*tanh(6*(t - 0.5)) - 0.07*tanh(6*(t - 1.5))"
    theta: random
    delta: 0
    duration: 2.0
    seed: 2
