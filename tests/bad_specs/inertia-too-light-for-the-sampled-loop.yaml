# expect: 22: controller.sample_time: total feedback gain on ξ reaches 15.02 (k_s1 up to 9.632, h up to 1.729); × T / M_min = 7.51e+06 > 2: the loop sampled at T = 0.0005 s diverges (largest bearable total gain none); by term the total gain is 9.632 k_s1 (64 %) + 5.384 robust term h²/(4ε) (36 %), so k_s1 (auto: k_ξ, δ_φ, i.e. the model's smoothness and the domain) is the knob: use a smoother model (e.g. a wider tanh), a smaller domain, a shorter sample time, or an explicit gain k_s1; or run `dcarc-gen tune`; the loop gain is the total gain / M_min (a light load is the critical case, theory §10): check plant.inertia.min
name: linear_motor_mass
description: Linear motor in newtons with an unknown moving mass, friction, cogging and load.
plant:
  states: [x1, x2]
  input: u
  inertia: {name: M, min: 1.0e-9, max: 0.085}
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
