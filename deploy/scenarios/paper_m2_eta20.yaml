# Paper, comparison method M2 (fuzzy AILC, no constraint handling), eta = 20.
#
# Leaves the kc = 0.07 band in the first iteration (paper Figure 2); kc is only monitored.
# 7 iterations of 6 s at dt = 0.2 ms.
# Values identical to tests/golden/paper_m2_eta20.yaml (checked by tests/scenario).

name: paper-m2-fuzzy-ailc-eta20
plant:
  M: 2.0            # link mass
  L: 1.0            # link length
  K: 10.0           # joint stiffness
  I: 0.5            # link inertia
  J: 2.0            # motor inertia
  g: 9.8
  u_min: -8.0       # actuator saturation
  u_max: 20.0
  initial_state: [0.5, -0.02, 1.45, -0.05]   # [q1, q1', q2, q2'] (nonzero initial error)
reference:
  # y_d,k(t) = (0.5 + 0.01 k/7) sin((1 + 0.01 k/7) t) + 0.2 cos t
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
  T: 6.0            # iteration length [s]
  dt: 0.0002        # 0.2 ms step (at 1 ms the paper's M1 gains chatter)
  Ts: 0.9           # desired error trajectory reaches zero at Ts [s]
  iterations: 7
controller:
  method: M2        # fuzzy AILC without constraint handling (comparison)
  c1: 5.0
  lambda: [5.0, 5.0, 2.0]
  iota: 12.0
  kc: 0.07          # monitored only: M2 never aborts
  zeta: 0.96
  alpha: 0.9
  beta: 2.0
  eta: 20.0
