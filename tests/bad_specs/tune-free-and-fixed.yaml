# expect: 21: tune.fixed: 'k_xi' is both free and fixed
name: motor
plant:
  states: [x1, x2]
  input: u
  parameters:
    b: {min: 0.5, max: 2.0}
  dynamics: "-b*x2"
  delta: 0.1
reference: "0.1*sin(t)"
domain:
  x1: [-0.2, 0.2]
  x2: [-1, 1]
controller:
  sample_time: 1.0e-4
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  gamma: 100
tune:
  free: [gamma, k_xi]
  fixed: [k_xi]
