# A 2-link arm with elastic joints in a vertical plane, the proposed law M1 on every joint.
#
# Link 1 is the paper's (m 2, l = lc = 1, I 0.5, K 10, J 2); link 2 a uniform rod (1 kg, 0.8 m).
# The bounds are about 1.5x the torque the arm needs along y_d + e_r. Beyond the paper
# (deploy/docs/arm.md): the centralised transform on the nominal chain, Ts = 1.5 s (at 0.9 s
# e_r asks joint 1 for 62 N m), delta_max 3 and one channel gain of 30 on both joints.
# Measured with fjm-sim: 10 iterations, no abort, no saturation; J_1 5.3e-4 -> 5.4e-5,
# J_2 8.3e-3 -> 9.3e-4.

name: arm2-m1
plant:
  g: 9.8
  links:
    - {m: 2.0, l: 1.0, lc: 1.0, I: 0.5, K: 10.0, J: 2.0, u_min: -20.0, u_max: 30.0}
    - {m: 1.0, l: 0.8, lc: 0.4, I: 0.21333333333333335, K: 10.0, J: 1.0, u_min: -4.0, u_max: 5.0}
  initial_state:
    q: [0.5, 0.3]
    q_dot: [-0.02, -0.02]
    theta: balance          # theta = q + K^-1 g(q): the motors hold the arm at rest
    theta_dot: [-0.05, -0.05]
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
  kc: [0.07, 0.07]
  delta_max: 3.0            # delta_hat in [0, 3]: its growth saturates the motors by k = 9
  theta_leakage_perp: 1.0   # leaks the part of theta_hat orthogonal to phi: bounded over 1000 iterations
  channel_gain: 30.0        # the same loop gain on both joints
  on_abort: last_completed  # an aborted trial teaches the laws nothing (its model state is kept)
  model_adaptation: {}      # identify the links' inertial parameters (deploy/docs/arm.md)
