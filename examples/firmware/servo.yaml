# The spec of the firmware example (main.c): the linear motor of ../linear_motor.yaml
# repeating a 1 s stroke for ever.
#
# A controller in the field runs for weeks. The reference declares its period, so
# that step_k evaluates y_d at the phase (k mod N)·T with N = period / sample_time
# = 10000 samples, reduced in integer arithmetic: the reference keeps its
# accuracy for every k, in single precision too. dcarc-gen checks that the
# expression repeats with this period (and refuses the spec otherwise). The
# start-up ramp of ../linear_motor.yaml, 1 - exp(-4t²), is not periodic: with it,
# step_k covers the time window domain.t only (DCARC_LINEAR_MOTOR_ERR_RANGE past
# 10 s). This stroke starts at rest instead: y_d(0) = 0 and ẏ_d(0) = 0.
name: servo
description: Linear motor servo repeating a 1 s stroke for ever (the firmware example).

plant:
  states: [x1, x2]          # x1 = position, x2 = velocity (x2 = x1')
  input: u                  # commanded acceleration (force / nominal mass)
  parameters:
    b:  {min: 0.5, max: 2.0, initial: 1.0}     # viscous friction / mass, 1/s
    fc: {min: 0.1, max: 1.0, initial: 0.5}     # Coulomb friction / mass, m/s²
    d:  {min: -1.0, max: 1.0, initial: 0.0}    # constant load / mass, m/s²
  dynamics: "-b*x2 - fc*tanh(x2/0.5) - d"
  delta: 0.2

# Desired position: a 0.1 m stroke and back, once a second, for ever.
reference:
  expr: "0.05*(1 - cos(2*pi*t))"
  period: 1.0               # seconds; a whole number of samples

# The time window must hold at least one period (the design checks the reference on it).
domain:
  x1: [-0.2, 0.2]
  x2: [-1.0, 1.0]
  t: [0, 2]

controller:
  law: dcarc
  sample_time: 1.0e-4       # 10 kHz
  poles: [-40]
  k_xi: 40
  epsilon: 0.01
  robust_term: quadratic
  gamma: {b: 500, fc: 500, d: 2000}
  safe_u: hold              # on a sensor fault, keep the last good command
