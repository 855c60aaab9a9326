# A new user's servo (issue 17's story): an arm on a 1 kHz loop, its gravity term in
# cm/s² (a regressor scaled by 981), Γ left to `dcarc-gen tune`. Not a bundled example:
# benchmarks/run.py times tuning it beside the examples.
name: servo_arm
description: Arm position servo with gravity (cm/s^2 units) and viscous friction.
plant:
  states: [q, w]            # angle (rad), angular velocity (rad/s)
  input: u                  # commanded angular acceleration (torque / inertia)
  parameters:
    b:  {min: 0.5, max: 3.0, initial: 1.0}       # viscous friction / inertia, 1/s
    fc: {min: 0.02, max: 0.06, initial: 0.03}    # gravity moment / inertia per cm/s²
    d:  {min: -2.0, max: 2.0, initial: 0.0}      # constant load torque / inertia
  dynamics: "-b*w - fc*981*sin(q) - d"
  delta: 0.5
reference: "0.3*sin(2*pi*0.5*t)*(1 - exp(-4*t**2))"
domain:
  q: [-0.6, 0.6]
  w: [-3.0, 3.0]
  t: [0, 10]
controller:
  law: dcarc
  sample_time: 1.0e-3       # 1 kHz
  poles: [-20]
  k_xi: 20
  epsilon: 0.5
  gamma: 1.0
tune:
  free: [gamma]
