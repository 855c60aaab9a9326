# expect: 18: controller.compensator: (A_c, C_c) is not observable (a requested pole cancels a compensator pole?); [24] needs a controllable and observable compensator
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
domain:
  x1: [-0.5, 0.5]
  x2: [-1.0, 1.0]
controller:
  law: dcarc
  sample_time: 1.0e-4
  l: [40]
  compensator: {type: explicit, A_c: [[0, 1], [-4, 0]], B_c: [0, 1], C_c: [0, 0]}
  k_xi: 40
  epsilon: 0.01
  gamma: {b: 10, fc: 10}
