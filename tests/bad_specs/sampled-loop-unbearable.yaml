# expect: 16: controller.sample_time: total feedback gain on ξ reaches 2.745e+04 (k_s1 up to 2.741e+04, h up to 1.25); × T = 2.75 > 2: the loop sampled at T = 0.0001 s diverges (largest bearable total gain 1.996e+04); by term the total gain is 2.741e+04 k_s1 (100 %) + 39.06 robust term h²/(4ε) (0 %), so k_s1 (auto: k_ξ, δ_φ, i.e. the model's smoothness and the domain) is the knob: use a smoother model (e.g. a wider tanh), a smaller domain, a shorter sample time, or an explicit gain k_s1; or run `dcarc-gen tune`
name: motor
plant:
  states: [x1, x2]
  input: u
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}
    fc: {min: 0.1, max: 1.0}
  dynamics: "-b*x2 - fc*tanh(x2/0.0002)"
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
  epsilon: 0.01
  gamma: {b: 10, fc: 10}
