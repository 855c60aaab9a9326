# expect: 8: plant.dynamics: f_0 is not finite on the operating domain: it is undefined or unbounded near x1 = -9.2546e-303 (division by zero, log or sqrt of a negative value?); shrink the domain or change the expression
name: motor
plant:
  states: [x1, x2]
  input: u
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}
    fc: {min: 0.1, max: 1.0}
  dynamics: "-b*x2 - fc*tanh(x2/0.5) + 0.001/x1"
  delta: 0.2
reference: "0.01*sin(t)"
domain:
  x1: [-0.2, 0.21]
  x2: [-1.0, 1.0]
controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  gamma: {b: 10, fc: 10}
