#include "planning/robots/accuracy.hpp"

#include <stdexcept>
#include <string>

namespace flexplan {

void AccuracyQuery::validate() const {
  if (samples < 0)
    throw std::invalid_argument("--samples: expected >= 0, got " + std::to_string(samples));
  if (robots && *robots < 1)
    throw std::invalid_argument("--robots: expected >= 1, got " + std::to_string(*robots));
  if (q && samples > 0)
    throw std::invalid_argument(
        "--q: not allowed with --samples (one configuration or random poses)");
}

}  // namespace flexplan
