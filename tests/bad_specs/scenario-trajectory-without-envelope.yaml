# expect: 13: scenarios[0].reference: only a spec whose reference is an envelope takes a trajectory per scenario (this spec's reference is an expression: the design is for that one)
name: motor
plant:
  states: [x1, x2]
  input: u
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}
    fc: {min: 0.1, max: 1.0}
  dynamics: "-b*x2 - fc*tanh(x2/0.5)"
  delta: 0.2
reference: "0.1*sin(t)"
scenarios:
  - name: run
    reference: "0.1*sin(2*t)"
    duration: 1.0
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
