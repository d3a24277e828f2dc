plant: {M: .nan, L: 1.0, K: .inf, I: 0.5, J: 2.0, g: -.inf, u_min: -8.0, u_max: 20.0,
        initial_state: [1e308, -0.02, 1.45, -0.05]}
reference:
  terms: [{amplitude: 2e9, frequency: 1.0}]
timing: {T: 4e5, dt: 0.001, Ts: 0.9, iterations: 1}
controller: {method: M3, c1: 2.0, lambda: [1.0, 2.0, 2.0], iota: 12.0, zeta: 0.9, eta: 10.0,
             kc: 0.07, delta_law: smooth}
