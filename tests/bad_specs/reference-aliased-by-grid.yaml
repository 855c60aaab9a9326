# expect: 12: domain.x1: the reference leaves the domain: the desired x1 is 0.1 at t = 15.62 s, outside [-0.01, 0.01]; widen the domain or slow the reference
name: motor
plant:
  states: [x1, x2]
  input: u
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}
    fc: {min: 0.1, max: 1.0}
  dynamics: "-b*x2 - fc*tanh(x2/0.5)"
  delta: 0.2
reference: "0.1*sin(4*pi*t)"
domain:
  x1: [-0.01, 0.01]
  x2: [-2.0, 2.0]
  t: [0, 1000]
controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  gamma: {b: 10, fc: 10}
