name: fuzz
plant: {M: 2.0, L: 1.0, K: 10.0, I: 0.5, J: 2.0, g: 9.8, u_min: -8.0, u_max: 20.0,
        initial_state: [0.5, -0.02, 1.45, -0.05]}
reference:
  terms:
    - {amplitude: 0.5, frequency: 1.0}
timing: {T: 0.05, dt: 0.001, Ts: 0.045, iterations: 3}
controller: {method: M1, c1: 2.0, lambda: [1.0, 2.0, 2.0], iota: 12.0, zeta: 0.9,
             eta: 10.0, alpha: 0.9, beta: 2.0, kc: 0.6}
