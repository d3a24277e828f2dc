# The short paper M1 scenario (T = 1 s, 3 iterations) with every lasting-learning option on
# (deploy/docs/learning.md) and a large seeded initial drift: iteration 0 aborts, so
# that on_abort: last_completed matters (iteration 1 learns from zero, not from the aborted trial).
# Used by the service tests lockstep_identity and resume_after_kill (FJM_TEST_SCENARIO) and the node
# tests: distributed == fjm-sim bit for bit, and a resume after SIGKILL in iteration 1.
name: short-m1-options
plant:
  M: 2.0
  L: 1.0
  K: 10.0
  I: 0.5
  J: 2.0
  g: 9.8
  u_min: -8.0
  u_max: 20.0
  initial_state: [0.5, -0.02, 1.45, -0.05]
  initial_drift: {std: [0.1, 0.0, 0.1, 0.0], seed: 2}
model: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8}
reference:
  offset: 0.0
  terms:
    - {amplitude: 0.5, amplitude_per_iteration: 0.0014285714285714286, frequency: 1.0,
       frequency_per_iteration: 0.0014285714285714286, phase: 0.0}
    - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}
timing: {T: 1.0, dt: 0.0002, Ts: 0.9, iterations: 3}
controller:
  method: M1
  c1: 2.0
  lambda: [1.0, 2.0, 2.0]
  iota: 12.0
  zeta: 0.9
  eta: 10.0
  alpha: 0.9
  beta: 2.0
  kc: 0.07
  fuzzy_width: 0.3
  learning_form: direct
  q_filter_tau: 0.01
  delta_max: 20.0
  theta_max: 50.0
  theta_leakage: 0.0001
  theta_leakage_perp: 1.0
  on_abort: last_completed
