# expect: 13: reference.envelope[1]: y_d^(1) in [-1.5, 1.5] leaves the domain of x2 [-1, 1]: the desired state x_d must stay in the operating domain; narrow the envelope or widen the domain
name: motor
plant:
  states: [x1, x2]
  input: u
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}
    fc: {min: 0.1, max: 1.0}
  dynamics: "-b*x2 - fc*tanh(x2/0.5)"
  delta: 0.2
reference:
  envelope:
    - [-0.1, 0.1]
    - [-1.5, 1.5]
    - [-5, 5]
domain:
  x1: [-0.2, 0.2]
  x2: [-1.0, 1.0]
controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  gamma: {b: 10, fc: 10}
