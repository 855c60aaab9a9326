# expect: 15: reference.envelope: an envelope is not available with input dynamics (their backstepping law needs y_d^(n+1) along one trajectory); give the reference as an expression
name: motor_force
plant:
  states: [x1, x2]
  input: u
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}
    r:  {min: 50.0, max: 70.0, initial: 60.0}
  dynamics: "-b*x2"
  delta: 0.2
  input_dynamics:
    input: v
    regressor: {r: "-u"}
    delta: 0.1
reference:
  envelope:
    - [-0.1, 0.1]
    - [-0.5, 0.5]
    - [-5, 5]
    - [-50, 50]
domain:
  x1: [-0.2, 0.2]
  x2: [-1.0, 1.0]
  u: [-40.0, 40.0]
controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-40]
  k_xi: 20
  epsilon: 0.01
  gamma: {b: 1, r: 1}
