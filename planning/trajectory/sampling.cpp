#include "planning/trajectory/sampling.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace flexplan {

std::vector<double> uniformTimes(double end, double dt) {
  if (!(dt > 0.0) || !(end >= 0.0) || !std::isfinite(end)) {
    throw std::invalid_argument("uniformTimes: need end >= 0 and dt > 0, got end = " +
                                std::to_string(end) + ", dt = " + std::to_string(dt));
  }
  std::vector<double> t;
  const long count = static_cast<long>(std::floor(end / dt + 1e-9));
  for (long k = 0; k <= count; ++k) t.push_back(k * dt);
  if (end - t.back() > 1e-9 * dt) t.push_back(end);
  return t;
}

}  // namespace flexplan
