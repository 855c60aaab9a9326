# Linear motor with an unknown moving mass, in physical units (theory §10).
#
# The course linear-motor model (ME 675): Newton's law with the force u in N,
#     x1' = x2                                                    (position, m)
#     M*x2' = u - B*x2 - Asc*tanh(x2/0.1)                        (velocity, m/s)
#               + Ars*sin(2*pi*x1/0.06) + Arc*cos(2*pi*x1/0.06) + d + Δ
# with the moving mass M ∈ [0.025, 0.085] kg unknown (the load changes), viscous
# friction B ∈ [0.1, 0.35] N·s/m, a smooth Coulomb friction of amplitude
# Asc ∈ [0.1, 0.15] N, a cogging force of period 0.06 m with unknown amplitude and
# phase (Ars, Arc), a constant disturbance d and a bounded remainder |Δ| ≤ 0.05 N.
# The reference 0.1(1 − cos 4πt) m repeats every 0.5 s.
#
# `inertia` makes the tool estimate M as theta_hat[0] (regressor −y_d''), keep the
# nominal M_n = 0.055 kg (box middle) in α_s1, add the mismatch |M − M_n|·m to the
# bounds of [32], use λ_V = min{…, 2k_ξ/M_max} and divide the sampled loop gain by
# M_min: the light load is the critical case. Certified at the course's 2 kHz:
# `dcarc-gen check` gives (total gain)·T/M_min = 0.25 and a guaranteed final
# |e_1| ≤ 63 mm (Theorem 3 with θ_0: conservative; the achieved error after the
# transient is ~50 µm RMS with a random Δ). The gains come from `dcarc-gen tune
# --accuracy 0.065` run with sample_time 1e-3, so that tune's (total gain)·T ≤ 0.5
# is ≤ 0.25 at 2 kHz (the margin the bundled examples keep); at 2 kHz itself tune
# reaches 24 mm with (total gain)·T/M_min up to 0.5. The smooth Coulomb friction has
# a 0.1 m/s width: its slope Asc/0.1 enters δ_φ [23] and k_s1 of [34]. With Δ = 0,
# M̂ (theta_hat[0]) is within 2 % of the true mass after 1 s (two periods) from
# M̂(0) = 0.055 kg (true 0.03 kg), 1.4 % after 2 s.
#
# DCARC vs ARC estimating M under 1 mm/s velocity noise:
#     dcarc-gen compare examples/linear_motor_mass.yaml --gammas 1,10 \
#         --noise x2=0.001 --duration 3 --runs 4
# no clear winner on any metric (RMS e_1 after the transient with noise: DCARC
# −2.4 % ± 4 % at Γ × 1, +5.3 % ± 12 % at Γ × 10; box-normalised θ̂ error +2.7 % ±
# 4.8 %, +6.0 % ± 5.3 %). The mass estimate alone (6 paired noisy 3 s runs, random
# true θ and Δ): final |M̂ − M|/M 1.24 % (DCARC) vs 1.25 % (ARC) at Γ × 1 and 1.61 %
# vs 1.63 % at Γ × 10. ARC's regressor of M, −a_r = −(y_d'' + m), differs from
# DCARC's −y_d'' only by m = −l_1 e_2, whose noise (11 × 1 mm/s) is small next to
# |y_d''| ≤ 16 m/s²: the noise advantage of desired compensation (theory §5) does not
# show at this noise level.
name: linear_motor_mass
description: Linear motor in newtons with an unknown moving mass, friction, cogging and load.

plant:
  states: [x1, x2]          # position (m), velocity (m/s)
  input: u                  # motor force, N
  inertia: {name: M, min: 0.025, max: 0.085}   # moving mass, kg (estimated)
  parameters:
    B:   {min: 0.1, max: 0.35}                 # viscous friction, N·s/m
    Asc: {min: 0.1, max: 0.15}                 # Coulomb friction, N
    Ars: {min: -0.02, max: 0.02, initial: 0.0} # cogging, sine part, N
    Arc: {min: -0.02, max: 0.02, initial: 0.0} # cogging, cosine part, N
    d:   {min: -0.1, max: 0.1, initial: 0.0}   # constant disturbance, N
  dynamics: "-B*x2 - Asc*tanh(x2/0.1) + Ars*sin(2*pi*x1/0.06) + Arc*cos(2*pi*x1/0.06) + d"
  delta: 0.05               # δ ≥ |Δ|, N

reference: "0.1*(1 - cos(4*pi*t))"

domain:
  x1: [-0.02, 0.22]
  x2: [-1.5, 1.5]
  t: [0, 10]

controller:
  law: dcarc
  sample_time: 5.0e-4       # 2 kHz
  poles: [-11.42]           # tuned (see the header)
  k_xi: 0.8985              # N·s/m: ξ decays at least at 2k_ξ/M_max
  epsilon: 0.1388
  gamma: {M: 1.0, B: 50, Asc: 50, Ars: 5, Arc: 5, d: 50}
  k_s1: auto
  delta_phi: auto
