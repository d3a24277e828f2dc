# The recommended starting point for a real plant (deploy/docs/learning.md "Recommended
# configuration"): the paper's task and plant (M1, kc = 0.07, the iteration-varying reference,
# 7 iterations of 6 s at dt = 0.2 ms) with the controller's nominal model written out, the
# lasting-learning options of lasting_m1.yaml (direct form with the zero-phase Q filter,
# fuzzy_width 0.3, delta_max 20, theta_leakage_perp 1, on_abort: last_completed; theta_max 200
# instead of 50)
# and the model_adaptation block of robust_m1.yaml (the model identified online, e_r re-anchored
# once when the identification moved). Replace plant and model by your machine's nominal values
# and the reference by your task. Measured: deploy/docs/benchmarks.md "Model error: the M x K grid".
name: recommended-m1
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
  fuzzy_width: 0.3            # narrower memberships: the fuzzy basis resolves the state
  learning_form: direct       # theta_k(t) = Q[theta_{k-1}](t) + D_k(t): no (1 - zeta) kc^2 / eta floor
  q_filter_tau: 0.01          # zero-phase forward-backward first-order Q filter [s]
  delta_max: 20.0             # delta_hat projected onto [0, 20] (beyond ~60 the loop chatters)
  theta_max: 200.0            # ||theta_hat||_2 <= 200 (lasting_m1: 50; under a model error the
                              # first trial's transient reaches 50: 200 keeps more plants)
  theta_leakage_perp: 1.0     # leakage of the part of theta_hat orthogonal to phi (stops its drift)
  on_abort: last_completed    # an aborted iteration teaches nothing
  model_adaptation:           # identify a = K/I and b = MgL/I online (state-variable filter + RLS),
    filter_bandwidth: 300.0   # carried across iterations; the error coordinates use the estimates
    reanchor_time: 0.034      # e_r rebuilt once at t = 0.034 s from the estimated error, only
    reanchor_threshold: 0.001 # if the estimates moved by > 0.1% since the iteration began
