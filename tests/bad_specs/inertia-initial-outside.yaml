# expect: 8: plant.inertia: initial estimate 0.1 lies outside [0.025, 0.085]
name: motor
plant:
  states: [x1, x2]
  input: u
  parameters:
    b:  {min: 0.1, max: 0.35}
  dynamics: "-b*x2"
  inertia: {name: M, min: 0.025, max: 0.085, initial: 0.1}
  delta: 0.2
reference: "0.1*sin(t)"
domain:
  x1: [-0.5, 0.5]
  x2: [-1.0, 1.0]
controller:
  sample_time: 1.0e-4
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  gamma: 10
