# expect: 6: plant.inertia.max: the feedback gain is not finite somewhere in the domain with this value (1e+200); check the number and its unit
name: linear_motor_mass
description: Linear motor in newtons with an unknown moving mass, friction, cogging and load.
plant:
  states: [x1, x2]
  input: u
  inertia: {name: M, min: 0.025, max: 1.0e200}
  parameters:
    B:   {min: 0.1, max: 0.35}
    Asc: {min: 0.1, max: 0.15}
    Ars: {min: -0.02, max: 0.02, initial: 0.0}
    Arc: {min: -0.02, max: 0.02, initial: 0.0}
    d:   {min: -0.1, max: 0.1, initial: 0.0}
  dynamics: "-B*x2 - Asc*tanh(x2/0.1) + Ars*sin(2*pi*x1/0.06) + Arc*cos(2*pi*x1/0.06) + d"
  delta: 0.05
reference: "0.1*(1 - cos(4*pi*t))"
domain:
  x1: [-0.02, 0.22]
  x2: [-1.5, 1.5]
  t: [0, 10]
controller:
  law: dcarc
  sample_time: 5.0e-4
  poles: [-11.42]
  k_xi: 0.8985
  epsilon: 0.1388
  gamma: {M: 1.0, B: 50, Asc: 50, Ars: 5, Arc: 5, d: 50}
  k_s1: auto
  delta_phi: auto
