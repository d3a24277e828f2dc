# Paper, proposed method M1, kc = 0.07, with a sensor model (plant.measurement):
# the controller sees 20-bit link and motor angles (2 pi / 2^20 rad, rounded to the nearest
# count) and the plant's velocities with N(0, (1e-4 rad/s)^2) noise, seeded from (seed, k, tick);
# the plant integrates the true state. Everything else as paper_m1_kc0.07.yaml. The JSON lines
# add J_true = max |x1_true - y_d - e_r|, max |x1_true - y_d| after Ts and max |x1 - x1_true|.

name: paper-m1-proposed-kc0.07-sensors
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
  measurement:                                 # what the controller receives (fjm/core/sensor.hpp)
    angle_resolution: 5.992112452678286e-06    # 2 pi / 2^20: 20-bit angles (q1, q2)
    noise_std: [0.0, 1.0e-4, 0.0, 1.0e-4]      # [q1, q1', q2, q2'] Gaussian noise std
    seed: 1
    velocity: measured                         # measured (default) | difference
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
