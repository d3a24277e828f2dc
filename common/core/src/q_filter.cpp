#include "fjm/core/q_filter.hpp"

#include <cmath>

#include "fjm/core/fastmath.hpp"
namespace fjm {

void zero_phase_lowpass(const double* in, double* out, std::size_t count, int width, double dt,
                        double tau) {
  if (count == 0 || width <= 0) return;
  const double a = -fm::expm1(-dt / tau);  // 1 - exp(-dt/tau), accurate for small dt/tau
  const std::size_t w = std::size_t(width);
  for (std::size_t j = 0; j < w; ++j) out[j] = in[j];
  for (std::size_t i = 1; i < count; ++i)
    for (std::size_t j = 0; j < w; ++j) {
      const double y = out[(i - 1) * w + j];
      out[i * w + j] = y + a * (in[i * w + j] - y);
    }
  for (std::size_t i = count - 1; i-- > 0;)
    for (std::size_t j = 0; j < w; ++j) {
      const double q = out[(i + 1) * w + j];
      out[i * w + j] = q + a * (out[i * w + j] - q);
    }
}

}  // namespace fjm
