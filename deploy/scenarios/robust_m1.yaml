# The paper's task and plant (M1, kc = 0.07, the iteration-varying reference, 7 iterations of 6 s
# at dt = 0.2 ms) with the controller's nominal model written explicitly (M 2.0, L 1.0, K 10,
# I 0.5, J 2.0, g 9.8) and the options recommended for a plant that differs from that model
# (deploy/docs/learning.md): controller.model_adaptation, delta_max 20 and
# on_abort: last_completed, on the paper's mixed learning law. No measurement section: studies add
# one, and a plant error (fjm-sweep robust_m1.yaml --vary plant.M=-10%:+10%:9).
#
# Measured (tests/bench/study_model_error.sh: fjm-sweep, 10 iterations, 20-bit angles, velocity
# noise 1e-4 rad/s; M, K, I, L, J off by +-2.5, 5, 10, 20% one at a time and 50 random plants
# within +-15%): on all 60 plants where the paper law with the exact model has no abort from k = 1
# on, this file has none either and J(9) within 2x that law's (ratio 0.05 .. 1.08); iteration 0
# does not abort on 57 of them (the exact-model law: 58). Of the 30 plants where the exact-model
# law aborts after k = 0 it holds 3 from k = 1 on (and one from k = 5). The paper law with this
# nominal model keeps the goal on 8. For the lowest J on an exact model (J(5) 7e-7 instead of 2e-3) see
# lasting_m1.yaml.
name: robust-m1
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
model:                # the controller's nominal model, written out (a plant error is a study)
  M: 2.0
  L: 1.0
  K: 10.0
  I: 0.5
  J: 2.0
  g: 9.8
reference:
  offset: 0.0
  terms:
    - amplitude: 0.5
      amplitude_per_iteration: 0.0014285714285714286   # 0.01/7
      frequency: 1.0
      frequency_per_iteration: 0.0014285714285714286   # 0.01/7
      phase: 0.0
    - amplitude: 0.2
      frequency: 1.0
      phase: 1.5707963267948966                        # pi/2: 0.2 cos t
timing:
  T: 6.0
  dt: 0.0002
  Ts: 0.9
  iterations: 7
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
  switching: tanh
  delta_max: 20.0             # delta_hat projected onto [0, 20] (beyond ~60 the 0.2 ms loop chatters)
  on_abort: last_completed    # an aborted trial teaches the law nothing (its model state is kept)
  model_adaptation:           # identify a = K/I and b = MgL/I online (state-variable filter + RLS),
    filter_bandwidth: 300.0   # carried across iterations; the error coordinates use the estimates
    reanchor_time: 0.034      # e_r rebuilt once at t = 0.034 s from the estimated error, only
    reanchor_threshold: 0.001 # if the estimates moved by > 0.1% since the iteration began
