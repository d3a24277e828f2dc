// The arms the tests share: link 1 the paper's (m 2, l = lc = 1, I 0.5, K 10, J 2), then
// uniform rods (link 2: 1 kg, 0.8 m; link 3: 0.5 kg, 0.5 m; further links 0.3 kg, 0.3 m).
#pragma once

#include <algorithm>
#include <string>

#include "fjm/core/arm.hpp"
#include "fjm/core/arm_controller.hpp"

namespace fjm::testing {

inline Link rod(double m, double l, double K, double J, double u_min, double u_max) {
  return Link{m, l, l / 2, m * l * l / 3, K, J, u_min, u_max};
}

inline ArmParams arm_links(int n) {
  ArmParams p;
  p.g = 9.8;
  const Link all[] = {Link{2, 1, 1, 0.5, 10, 2, -20, 30}, Link{1, 0.8, 0.4, 0.21333333333333335, 10, 1, -4, 5},
                      rod(0.5, 0.5, 10, 0.5, -2, 4),     rod(0.3, 0.3, 10, 0.3, -3, 3),
                      rod(0.3, 0.3, 10, 0.3, -3, 3),     rod(0.3, 0.3, 10, 0.3, -3, 3),
                      rod(0.3, 0.3, 10, 0.3, -3, 3)};
  for (int i = 0; i < n; ++i) p.links.push_back(all[i]);
  if (n >= 3) {  // about 1.5x what the 3-link arm needs along y_d + e_r
    p.links[0].u_min = -26, p.links[0].u_max = 42;
    p.links[1].u_min = -8, p.links[1].u_max = 12.5;
  }
  if (n >= 4)  // a speed case: joints 1-3 carry more than the 3-link arm's links
    for (Link& L : p.links) L.u_min *= 3, L.u_max *= 3;
  return p;
}

// q(0) = [0.5, 0.3, 0.2, 0.1 ...], link velocities -0.02, motor velocities -0.05, motor angles
// balancing gravity.
inline ArmState arm_initial_state(const ArmParams& p) {
  ArmState x;
  const double q0[] = {0.5, 0.3, 0.2, 0.1, 0.1, 0.1, 0.1};
  for (int i = 0; i < p.n(); ++i) {
    x.q[std::size_t(i)] = q0[i];
    x.qd[std::size_t(i)] = -0.02;
    x.thd[std::size_t(i)] = -0.05;
  }
  x.th = gravity_balance(p, x.q);
  return x;
}

// The n-link scenario: joint 1 follows the paper's reference, joint 2 0.3 sin t + 0.1 cos t,
// joint 3 0.2 sin t + 0.1 cos t, further joints 0.1 sin t + 0.1 cos t, each growing like the paper's (a_k, w_k + 0.01 k / 7); the
// paper's gains and kc on every joint, delta_max 3, theta_leakage_perp 1, channel gain 30, on_abort last_completed,
// model adaptation with its defaults; T = 6 s, dt = 0.2 ms, Ts = 1.5 s (at the paper's 0.9 s
// e_r's fourth derivative asks joint 1, which carries the rest of the arm, for 62 N m).
inline ArmScenario arm_scenario(int n, int iterations = 10, double kc = 0.07) {
  ArmScenario s;
  s.name = "arm" + std::to_string(n);
  s.plant = arm_links(n);
  s.model = s.plant;
  const double grow = 0.01 / 7;
  for (int j = 0; j < n; ++j) {
    ReferenceSpec r;
    const double amplitude[] = {0.5, 0.3, 0.2, 0.1, 0.1, 0.1, 0.1};
    const double a = amplitude[j];
    r.terms.push_back(ReferenceTerm{a, grow, 1.0, grow, 0.0});
    r.terms.push_back(ReferenceTerm{j == 0 ? 0.2 : 0.1, 0, 1.0, 0, 1.5707963267948966});
    s.reference.push_back(r);
  }
  s.timing.T = 6;
  s.timing.dt = 2e-4;
  s.timing.Ts = 1.5;
  s.timing.iterations = iterations;
  ControllerParams& c = s.controller;
  c.method = Method::M1;
  c.c1 = 2;
  c.lambda = {1, 2, 2};
  c.iota = 12;
  c.zeta = 0.9;
  c.eta = 10;
  c.alpha = 0.9;
  c.beta = 2;
  s.kc.assign(std::size_t(n), kc);
  c.delta_max = 3;        // delta_hat in [0, 3]: its growth would saturate the motors by k = 9
  c.theta_leakage_perp = 1;  // theta_hat bounded over 1000 iterations
  s.channel_gain = 30;    // the same loop gain on every joint (link 3's would be 480)
  c.on_abort = OnAbort::LastCompleted;
  c.model_adaptation = ModelAdaptation{};
  s.initial_state = arm_initial_state(s.plant);
  s.theta_balance = true;
  return s;
}

}  // namespace fjm::testing
