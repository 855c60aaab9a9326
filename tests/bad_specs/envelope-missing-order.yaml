# expect: 11: reference.envelope: expected 3 intervals [low, high] (y_d .. y_d^(2) for a plant of order 2), got 2: missing y_d^(2)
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
    - [-0.5, 0.5]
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
