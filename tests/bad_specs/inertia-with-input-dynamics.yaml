# expect: 8: plant.inertia: an unknown inertia with input dynamics is not supported: the backstepping design of [42]-[55] assumes ẋ_n = f + u; remove 'inertia' (divide the dynamics by a nominal mass) or the input dynamics
name: motor
plant:
  states: [x1, x2]
  input: u
  parameters:
    b:  {min: 0.1, max: 0.35}
  dynamics: "-b*x2"
  inertia: {name: M, min: 0.025, max: 0.085}
  input_dynamics: {input: v, known: "-10*u"}
  delta: 0.2
reference: "0.1*sin(t)"
domain:
  x1: [-0.5, 0.5]
  x2: [-1.0, 1.0]
  u: [-10, 10]
controller:
  sample_time: 1.0e-4
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  gamma: 10
