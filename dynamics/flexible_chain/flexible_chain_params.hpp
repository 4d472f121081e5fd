#pragma once
// Parameters of a planar chain of n revolute joints and n flexible Euler–Bernoulli links (seed
// 001). All SI units. Plain values; validate() throws std::invalid_argument naming the field.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace flexplan {

struct FlexibleLinkParams {
  double length = 0.0;          ///< m (> 0)
  int elements = 4;             ///< cubic Hermite elements (>= 1)
  double youngs_modulus = 0.0;  ///< Pa (> 0)
  double shear_modulus = 0.0;   ///< Pa, recorded only (Euler–Bernoulli ignores shear)
  double density = 0.0;         ///< kg/m^3 (> 0)
  double area = 0.0;            ///< cross-section area, m^2 (> 0)
  double second_moment = 0.0;   ///< second moment of area for in-plane bending, m^4 (> 0)
  double tip_mass = 0.0;        ///< lumped mass at the distal end, kg (>= 0)
  double tip_inertia = 0.0;     ///< its rotary inertia about the out-of-plane axis, kg m^2 (>= 0)

  /// Sets area and second moment of a rectangle: in_plane is the bending thickness (in the plane
  /// of motion), out_of_plane the height.  A = b h,  I = h b^3 / 12  with b = in_plane.
  void setRectangle(double in_plane, double out_of_plane);
  double massPerLength() const { return density * area; }
  double bendingStiffness() const { return youngs_modulus * second_moment; }
};

/// How each link's transverse deflection is parametrized (FlexibleChainModel).
enum class ElasticModel {
  FiniteElement,  ///< the nodal (v, θ) of every element: 2 e_i coordinates per link
  Modal,          ///< the amplitudes of the link's first k FE modes: k coordinates per link
};

struct FlexibleChainParams {
  std::vector<double> hub_inertia;        ///< n, kg m^2 (>= 0); hub i rotates with link i's frame
  std::vector<FlexibleLinkParams> links;  ///< n
  double payload_mass = 0.0;              ///< kg at the endpoint (>= 0)
  double payload_inertia = 0.0;           ///< kg m^2 (>= 0)
  Eigen::Vector2d gravity = Eigen::Vector2d::Zero();  ///< m/s^2 in the plane of motion
  double damping_alpha = 0.0;                         ///< Rayleigh: C = alpha M_ff + beta K (>= 0)
  double damping_beta = 0.0;
  ElasticModel model = ElasticModel::FiniteElement;
  /// Modal only: k modes per link, 1 <= k <= 2 e_i for every link i (ignored otherwise).
  int modes_per_link = 3;

  int joints() const { return static_cast<int>(links.size()); }
  /// Throws std::invalid_argument with the offending field path (e.g. "links[1].length").
  void validate() const;
};

}  // namespace flexplan
