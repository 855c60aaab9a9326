# Benchmark plant with an expensive regressor (trigonometric and exponential terms),
# for the paper's claim that desired compensation reduces on-line computation:
# with DCARC φ_d depends on the reference only and can come from a table (step_k).
name: expensive
plant:
  states: [x1, x2]
  parameters:
    a: {min: 0.5, max: 2.0}
    b: {min: -1.0, max: 1.0}
    c: {min: -1.0, max: 1.0}
    d: {min: -0.5, max: 0.5}
  dynamics: "-a*x2 - b*sin(x1)*cos(x2) - c*exp(-x1**2)*tanh(x2/0.5) - d*atan(x1*x2)"
  delta: 0.1
reference: "0.3*sin(t)"
domain:
  x1: [-0.5, 0.5]
  x2: [-0.5, 0.5]
  t: [0, 10]
controller:
  law: dcarc
  sample_time: 1.0e-4
  poles: [-30]
  k_xi: 30
  epsilon: 0.01
  gamma: 10
