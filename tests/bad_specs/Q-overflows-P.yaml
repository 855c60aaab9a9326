# expect: 19: controller.Q_xi: P_ξ solving A_ξᵀP_ξ + P_ξA_ξ = −Q_ξ [30] is not finite in double precision: choose poles (or l) and Q_ξ of moderate magnitude and spread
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
  poles: [-40]
  k_xi: 40
  Q_xi: [[1.0e+308]]
  epsilon: 0.01
  gamma: {b: 10, fc: 10}
