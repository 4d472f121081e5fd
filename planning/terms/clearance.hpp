#pragma once
// Keeping points (a tool point, a mobile robot's centre) clear of obstacles.
//
// Shapes (3-D; planar problems use points with z = 0 and vertical cylinders):
//   Sphere            |p - c| <= radius
//   AlignedBox        |p_i - c_i| <= h_i for i = x, y, z (axis-aligned, half extents h >= 0)
//   VerticalCylinder  |(p_x, p_y) - c| <= radius and z_min <= p_z <= z_max (default: infinite in z;
//                     a planar circular obstacle)
//   HalfSpace         the obstacle is n·p < offset; n·p >= offset is free (n a unit vector; a
//                     workspace wall)
// signedDistance(): the signed distance d(p) (> 0 outside, < 0 inside: minus the depth) and its
// gradient ∂d/∂p. Every shape is convex, so d is convex, and where it is not differentiable the
// gradient returned is a subgradient:
//   Sphere            smooth but at the centre (gradient 0 there).
//   AlignedBox        outside: the distance to the closest surface point, C¹ (the gradient turns
//                     continuously around edges and corners: at p - c = (2, 2, 2) from the unit
//                     cube h = (1, 1, 1), d = sqrt(3) with gradient (1, 1, 1)/sqrt(3)); not
//                     differentiable on the box's edges and corners themselves (d = 0 there) and
//                     inside on the medial planes where two faces are equally near; at both the
//                     gradient is the first such axis' face normal (x before y before z), and 0 at
//                     p_i = c_i on that axis.
//   VerticalCylinder  outside C¹, including around the rim circles (there d = sqrt(d_r² + d_z²));
//                     not differentiable on the rim itself, inside on the cone where side and cap
//                     are equally near (the side's radial gradient is taken) and on the axis
//                     (radial gradient 0).
//   HalfSpace         smooth (gradient n).
// A point with a radius r (a ball around it, e.g. a robot's enclosing circle) is clear by d - r.
//
// ClearanceTerm: one row per obstacle, min over a sample grid of (d(p_k) - R) >= 0 with
// R = point_radius + clearance. Sampled: the plain minimum, Jacobian at the first argmin
// (non-smooth where the argmin switches). Refined: the parabola through the smallest sample and its
// neighbours (never above it), continuous up to interpolation error as the argmin switches; its
// Jacobian is exact for the parabola (kinks remain where the argmin moves, where it is the first or
// last grid sample, or the curvature changes sign). An empty grid gives +inf (no constraint).
// SampleClearanceTerm: one row per sample of a fixed set and obstacle, d(p_k) - R >= 0.
#include <span>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "planning/terms/term.hpp"

namespace flexplan {

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0.0;  ///< m, >= 0
};

struct AlignedBox {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();  ///< m, >= 0 each
};

struct VerticalCylinder {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< axis at (x, y)
  double radius = 0.0;                               ///< m, >= 0
  double z_min = -kInfinity;                         ///< m, <= z_max; ±inf for an open end
  double z_max = kInfinity;
};

struct HalfSpace {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit, pointing into the free side
  double offset = 0.0;                                ///< free side: normal·p >= offset
};

using Shape = std::variant<Sphere, AlignedBox, VerticalCylinder, HalfSpace>;

/// Signed distance d (m) from a point to a shape's surface and ∂d/∂p (3).
struct SignedDistance {
  double distance = 0.0;
  Eigen::Vector3d gradient = Eigen::Vector3d::Zero();
};

/// d(p) and its (sub)gradient, see the file comment. Does not validate the shape.
SignedDistance signedDistance(const Shape& shape, const Eigen::Vector3d& p);
/// For a ball of radius r >= 0 around p: d(p) - r, same gradient.
SignedDistance signedDistance(const Shape& shape, const Eigen::Vector3d& p, double radius);
/// Throws std::invalid_argument naming `who` for a shape with a negative or NaN size, non-finite
/// centre, z_min > z_max or a normal that is not unit (to 1e-12).
void validateShape(const Shape& shape, const std::string& who);

/// An obstacle and its row name (empty: "clearance<i+1>" for the i-th obstacle of a term).
struct Obstacle {
  Shape shape;
  std::string name;
};

/// Rows <name_i> = min_{k in grid} d_i(p_k) - R >= 0 (bounds 0 .. +inf), one per obstacle, in
/// order.
class ClearanceTerm {
 public:
  enum class Minimum { Sampled, Refined };
  /// point_radius, clearance >= 0; R = point_radius + clearance.
  ClearanceTerm(std::vector<Obstacle> obstacles, double point_radius, double clearance,
                Minimum minimum = Minimum::Sampled);
  const TermRows& rows() const { return rows_; }
  int size() const { return rows_.size(); }
  double inflation() const { return inflation_; }

  /// points: 2 (x, y; z = 0) or 3 channels, Jacobians c x n with a Jacobian; grid indices < K.
  void evaluate(const SampledSignal& points, std::span<const Eigen::Index> grid,
                TermOutput out) const;

 private:
  void obstacleRow(const Shape& shape, const SampledSignal& points,
                   std::span<const Eigen::Index> grid, int row, TermOutput& out) const;
  std::vector<Obstacle> obstacles_;
  double inflation_ = 0.0;
  Minimum minimum_ = Minimum::Sampled;
  TermRows rows_;
};

/// Rows <name_i>@<t_k> = d_i(p_k) - R >= 0 (bounds 0 .. +inf) for every k of a fixed sample set and
/// obstacle i, sample-major (k, then i). Jacobian (∂d_i/∂p)ᵀ ∂p_k/∂x.
class SampleClearanceTerm {
 public:
  SampleClearanceTerm(std::vector<Obstacle> obstacles, double point_radius, double clearance,
                      std::vector<Eigen::Index> samples, std::span<const double> times);
  const TermRows& rows() const { return rows_; }
  int size() const { return rows_.size(); }
  void evaluate(const SampledSignal& points, TermOutput out) const;

 private:
  std::vector<Obstacle> obstacles_;
  double inflation_ = 0.0;
  std::vector<Eigen::Index> samples_;
  TermRows rows_;
};

}  // namespace flexplan
