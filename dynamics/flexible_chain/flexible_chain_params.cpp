#include "dynamics/flexible_chain/flexible_chain_params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flexplan {
namespace {

void requirePositive(const std::string& field, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    std::ostringstream msg;
    msg << "flexible chain: " << field << " must be a finite number > 0, got " << value;
    throw std::invalid_argument(msg.str());
  }
}

void requireNonNegative(const std::string& field, double value) {
  if (!(value >= 0.0) || !std::isfinite(value)) {
    std::ostringstream msg;
    msg << "flexible chain: " << field << " must be a finite number >= 0, got " << value;
    throw std::invalid_argument(msg.str());
  }
}

}  // namespace

void FlexibleLinkParams::setRectangle(double in_plane, double out_of_plane) {
  area = in_plane * out_of_plane;
  second_moment = out_of_plane * in_plane * in_plane * in_plane / 12.0;
}

void FlexibleChainParams::validate() const {
  if (links.empty()) {
    throw std::invalid_argument("flexible chain: links must have at least 1 entry, got 0");
  }
  if (hub_inertia.size() != links.size()) {
    std::ostringstream msg;
    msg << "flexible chain: joints must have one entry per link: expected " << links.size()
        << ", got " << hub_inertia.size();
    throw std::invalid_argument(msg.str());
  }
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::string at = "links[" + std::to_string(i) + "].";
    const FlexibleLinkParams& link = links[i];
    requirePositive(at + "length", link.length);
    requirePositive(at + "youngs_modulus", link.youngs_modulus);
    requirePositive(at + "density", link.density);
    requirePositive(at + "area", link.area);
    requirePositive(at + "second_moment", link.second_moment);
    requireNonNegative(at + "shear_modulus", link.shear_modulus);
    requireNonNegative(at + "tip_mass", link.tip_mass);
    requireNonNegative(at + "tip_inertia", link.tip_inertia);
    if (link.elements < 1 || link.elements > 200) {
      std::ostringstream msg;
      msg << "flexible chain: " << at << "elements must be in [1, 200], got " << link.elements;
      throw std::invalid_argument(msg.str());
    }
    requireNonNegative("joints[" + std::to_string(i) + "].hub_inertia", hub_inertia[i]);
  }
  requireNonNegative("payload.mass", payload_mass);
  requireNonNegative("payload.inertia", payload_inertia);
  requireNonNegative("damping.alpha", damping_alpha);
  requireNonNegative("damping.beta", damping_beta);
  if (model == ElasticModel::Modal) {
    for (std::size_t i = 0; i < links.size(); ++i) {
      const int dofs = 2 * links[i].elements;
      if (modes_per_link < 1 || modes_per_link > dofs) {
        std::ostringstream msg;
        msg << "flexible chain: modes_per_link must be in [1, " << dofs << "] (2 x links[" << i
            << "].elements, the link's elastic coordinates), got " << modes_per_link;
        throw std::invalid_argument(msg.str());
      }
    }
  }
  if (!gravity.allFinite()) throw std::invalid_argument("flexible chain: gravity must be finite");
}

}  // namespace flexplan
