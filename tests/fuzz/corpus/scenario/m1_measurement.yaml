# tests/services: short_m1_T1.yaml with plant.measurement on (20-bit angles, velocity noise
# 1e-4 rad/s): services.lockstep_identity_sensors and services.resume_after_kill_sensors run on it.

name: short-m1-T1-sensors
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
  measurement:
    angle_resolution: 5.992112452678286e-06   # 2 pi / 2^20
    noise_std: [0.0, 1.0e-4, 0.0, 1.0e-4]
    seed: 11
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
  T: 1.0            # iteration length [s]
  dt: 0.0002        # 0.2 ms step (at 1 ms the paper's M1 gains chatter)
  Ts: 0.9           # desired error trajectory reaches zero at Ts [s]
  iterations: 3
controller:
  method: M1        # proposed: error-tracking AILC with barrier (constraint |eps1| < kc)
  c1: 2.0
  lambda: [1.0, 2.0, 2.0]
  iota: 12.0
  zeta: 0.9
  eta: 10.0
  alpha: 0.9
  beta: 2.0
  kc: 0.07
  switching: tanh
