# A 3-link arm with elastic joints in a vertical plane, the proposed law M1 on every joint.
#
# Link 1 is the paper's (m 2, l = lc = 1, I 0.5, K 10, J 2); links 2 and 3 uniform rods
# (1 kg, 0.8 m; 0.5 kg, 0.5 m).
# The bounds are about 1.5x the torque the arm needs along y_d + e_r. Beyond the paper
# (deploy/docs/arm.md): the centralised transform on the nominal chain, Ts = 1.5 s (at 0.9 s
# e_r asks joint 1 for 62 N m), delta_max 3 and one channel gain of 30 on every joint (in
# torque units link 3's channel would have 480 and every iteration aborts).
# Measured with fjm-sim: 10 iterations, no abort; J_3 3.7e-2 -> 3.9e-3; joint 1 saturates on
# 4-10 ticks per iteration.

name: arm3-m1
plant:
  g: 9.8
  links:
    - {m: 2.0, l: 1.0, lc: 1.0, I: 0.5, K: 10.0, J: 2.0, u_min: -26.0, u_max: 42.0}
    - {m: 1.0, l: 0.8, lc: 0.4, I: 0.21333333333333335, K: 10.0, J: 1.0, u_min: -8.0, u_max: 12.5}
    - {m: 0.5, l: 0.5, lc: 0.25, I: 0.041666666666666664, K: 10.0, J: 0.5, u_min: -2.0, u_max: 4.0}
  initial_state:
    q: [0.5, 0.3, 0.2]
    q_dot: [-0.02, -0.02, -0.02]
    theta: balance          # theta = q + K^-1 g(q): the motors hold the arm at rest
    theta_dot: [-0.05, -0.05, -0.05]
reference:
  joints:
    - terms:                # the paper's: (0.5 + 0.01 k/7) sin((1 + 0.01 k/7) t) + 0.2 cos t
        - {amplitude: 0.5, amplitude_per_iteration: 0.0014285714285714286, frequency: 1.0,
           frequency_per_iteration: 0.0014285714285714286}
        - {amplitude: 0.2, frequency: 1.0, phase: 1.5707963267948966}
    - terms:                # (0.3 + 0.01 k/7) sin((1 + 0.01 k/7) t) + 0.1 cos t
        - {amplitude: 0.3, amplitude_per_iteration: 0.0014285714285714286, frequency: 1.0,
           frequency_per_iteration: 0.0014285714285714286}
        - {amplitude: 0.1, frequency: 1.0, phase: 1.5707963267948966}
    - terms:                # (0.2 + 0.01 k/7) sin((1 + 0.01 k/7) t) + 0.1 cos t
        - {amplitude: 0.2, amplitude_per_iteration: 0.0014285714285714286, frequency: 1.0,
           frequency_per_iteration: 0.0014285714285714286}
        - {amplitude: 0.1, frequency: 1.0, phase: 1.5707963267948966}
timing:
  T: 6.0
  dt: 0.0002
  Ts: 1.5
  iterations: 10
controller:
  method: M1
  c1: 2.0
  lambda: [1.0, 2.0, 2.0]
  iota: 12.0
  zeta: 0.9
  eta: 10.0
  alpha: 0.9
  beta: 2.0
  kc: [0.07, 0.07, 0.07]
  delta_max: 3.0            # delta_hat in [0, 3]: its growth saturates the motors by k = 9
  theta_leakage_perp: 1.0   # leaks the part of theta_hat orthogonal to phi: bounded over 1000 iterations
  channel_gain: 30.0        # the same loop gain on every joint
  on_abort: last_completed  # an aborted trial teaches the laws nothing (its model state is kept)
  model_adaptation: {}      # identify the links' inertial parameters (deploy/docs/arm.md)
