name: m2-drift
plant: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0,
        initial_state: [0.5, -0.02, 1.45, -0.05],
        initial_drift: {std: [0.01, 0.0, 0.01, 0.0], seed: 18446744073709551615}}
model: {M: 2.2, K: 9.0}
reference:
  offset: 0.1
  terms:
    - {amplitude: 0.5, amplitude_per_iteration: 0.001, frequency: 1.0, frequency_per_iteration: 0.002, phase: 0.3}
timing: {T: 0.05, dt: 0.001, Ts: 0.045, iterations: 2}
controller: {method: M2, c1: 2.0, lambda: [1.0, 2.0, 2.0], iota: 12.0, zeta: 0.9, eta: 15.0,
             alpha: 0.9, beta: 2.0, switching: sign, fuzzy_width: 0.02, on_violation: monitor}
