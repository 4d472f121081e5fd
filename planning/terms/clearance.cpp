#include "planning/terms/clearance.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace flexplan {
namespace {

double sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }

SignedDistance sphereDistance(const Sphere& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d e = p - s.center;
  const double r = e.norm();
  SignedDistance d;
  d.distance = r - s.radius;
  if (r > 0.0) d.gradient = e / r;
  return d;
}

SignedDistance boxDistance(const AlignedBox& b, const Eigen::Vector3d& p) {
  const Eigen::Vector3d e = p - b.center;
  const Eigen::Vector3d q = e.cwiseAbs() - b.half_extents;  // > 0: outside that pair of faces
  SignedDistance d;
  if ((q.array() > 0.0).any()) {
    const Eigen::Vector3d outside = q.cwiseMax(0.0);
    d.distance = outside.norm();
    for (int i = 0; i < 3; ++i) d.gradient[i] = sign(e[i]) * outside[i] / d.distance;
    return d;
  }
  int nearest = 0;  // the face pair nearest from inside: the largest q, first on ties
  for (int i = 1; i < 3; ++i) {
    if (q[i] > q[nearest]) nearest = i;
  }
  d.distance = q[nearest];
  d.gradient[nearest] = sign(e[nearest]);
  return d;
}

SignedDistance cylinderDistance(const VerticalCylinder& c, const Eigen::Vector3d& p) {
  const Eigen::Vector2d e = p.head<2>() - c.center;
  const double r = e.norm();
  const double radial = r - c.radius;
  Eigen::Vector3d u = Eigen::Vector3d::Zero();  // radial unit vector, 0 on the axis
  if (r > 0.0) u.head<2>() = e / r;
  // Axial: distance beyond the nearer cap (negative inside the z range); -inf without caps.
  const double below = c.z_min - p.z(), above = p.z() - c.z_max;
  const double axial = std::max(below, above);
  const double axial_sign = above >= below ? 1.0 : -1.0;
  SignedDistance d;
  if (radial > 0.0 && axial > 0.0) {  // beyond the rim circle
    d.distance = std::sqrt(radial * radial + axial * axial);
    d.gradient = (radial * u + Eigen::Vector3d(0.0, 0.0, axial * axial_sign)) / d.distance;
  } else if (radial >= axial) {
    d.distance = radial;
    d.gradient = u;
  } else {
    d.distance = axial;
    d.gradient.z() = axial_sign;
  }
  return d;
}

SignedDistance halfSpaceDistance(const HalfSpace& h, const Eigen::Vector3d& p) {
  SignedDistance d;
  // Written out so that an axis normal gives exactly p_i - offset (or offset - p_i).
  d.distance = h.normal.x() * p.x() + h.normal.y() * p.y() + h.normal.z() * p.z() - h.offset;
  d.gradient = h.normal;
  return d;
}

void requireNonNegative(const std::string& who, const char* what, double value) {
  if (!(value >= 0.0))
    throw std::invalid_argument(who + ": " + what + " must be >= 0, got " + std::to_string(value));
}

// The i-th obstacle's name and its validated shape.
std::vector<Obstacle> namedObstacles(std::vector<Obstacle> obstacles, const char* who) {
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    if (obstacles[i].name.empty()) obstacles[i].name = "clearance" + std::to_string(i + 1);
    validateShape(obstacles[i].shape, std::string(who) + ": obstacle " + obstacles[i].name);
  }
  return obstacles;
}

double inflationOf(const char* who, double point_radius, double clearance) {
  requireNonNegative(who, "point_radius", point_radius);
  requireNonNegative(who, "clearance", clearance);
  return point_radius + clearance;
}

void checkIndices(const char* who, std::span<const Eigen::Index> samples, Eigen::Index count) {
  for (const Eigen::Index k : samples) {
    if (k < 0 || k >= count) {
      throw std::invalid_argument(std::string(who) + ": sample index " + std::to_string(k) +
                                  " outside 0.." + std::to_string(count - 1));
    }
  }
}

void checkPoints(const char* who, const SampledSignal& points, const TermOutput& out) {
  if (points.channels() != 2 && points.channels() != 3) {
    throw std::invalid_argument(std::string(who) + ": points have " +
                                std::to_string(points.channels()) +
                                " channels, expected 2 (x, y) or 3 (x, y, z)");
  }
  points.check(who, points.channels(), out.withJacobian(), out.columns());
}

Eigen::Vector3d pointAt(const SampledSignal& points, Eigen::Index k) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  p.head(points.channels()) = points.values.col(k);
  return p;
}

// row (=|+=) weight (∂d/∂p)ᵀ ∂p_k/∂x over the point's channels.
template <class Row>
void chain(const SampledSignal& points, Eigen::Index k, const Eigen::Vector3d& gradient,
           double weight, Row&& row, bool accumulate) {
  const MatrixView J = points.jacobians.at(k);
  const Eigen::Index c = points.channels();
  if (accumulate) {
    row.noalias() += (weight * gradient.head(c)).transpose() * J;
  } else {
    row.noalias() = (weight * gradient.head(c)).transpose() * J;
  }
}

}  // namespace

SignedDistance signedDistance(const Shape& shape, const Eigen::Vector3d& p) {
  struct Visit {
    const Eigen::Vector3d& p;
    SignedDistance operator()(const Sphere& s) const { return sphereDistance(s, p); }
    SignedDistance operator()(const AlignedBox& b) const { return boxDistance(b, p); }
    SignedDistance operator()(const VerticalCylinder& c) const { return cylinderDistance(c, p); }
    SignedDistance operator()(const HalfSpace& h) const { return halfSpaceDistance(h, p); }
  };
  return std::visit(Visit{p}, shape);
}

SignedDistance signedDistance(const Shape& shape, const Eigen::Vector3d& p, double radius) {
  SignedDistance d = signedDistance(shape, p);
  d.distance -= radius;
  return d;
}

void validateShape(const Shape& shape, const std::string& who) {
  struct Visit {
    const std::string& who;
    void finite(const char* what, bool ok) const {
      if (!ok) throw std::invalid_argument(who + ": " + what + " must be finite");
    }
    void operator()(const Sphere& s) const {
      finite("sphere centre", s.center.allFinite());
      requireNonNegative(who, "sphere radius", s.radius);
    }
    void operator()(const AlignedBox& b) const {
      finite("box centre", b.center.allFinite());
      for (int i = 0; i < 3; ++i) requireNonNegative(who, "box half extent", b.half_extents[i]);
    }
    void operator()(const VerticalCylinder& c) const {
      finite("cylinder axis", c.center.allFinite());
      requireNonNegative(who, "cylinder radius", c.radius);
      if (std::isnan(c.z_min) || std::isnan(c.z_max) || c.z_min > c.z_max) {
        throw std::invalid_argument(who + ": cylinder needs z_min <= z_max, got " +
                                    std::to_string(c.z_min) + " > " + std::to_string(c.z_max));
      }
    }
    void operator()(const HalfSpace& h) const {
      finite("half-space offset", std::isfinite(h.offset));
      if (!(std::abs(h.normal.norm() - 1.0) <= 1e-12)) {
        throw std::invalid_argument(who + ": half-space normal must be a unit vector, got length " +
                                    std::to_string(h.normal.norm()));
      }
    }
  };
  std::visit(Visit{who}, shape);
}

// ---- ClearanceTerm ------------------------------------------------------------------------------

ClearanceTerm::ClearanceTerm(std::vector<Obstacle> obstacles, double point_radius, double clearance,
                             Minimum minimum)
    : obstacles_(namedObstacles(std::move(obstacles), "clearance")),
      inflation_(inflationOf("clearance", point_radius, clearance)),
      minimum_(minimum) {
  for (const Obstacle& o : obstacles_) rows_.add(o.name, 0.0, kInfinity);
}

void ClearanceTerm::evaluate(const SampledSignal& points, std::span<const Eigen::Index> grid,
                             TermOutput out) const {
  out.check("clearance", size());
  checkPoints("clearance", points, out);
  checkIndices("clearance", grid, points.samples());
  for (int i = 0; i < size(); ++i)
    obstacleRow(obstacles_[static_cast<std::size_t>(i)].shape, points, grid, i, out);
}

// The minimum (plain or refined) over the grid for one obstacle, into row `row`.
void ClearanceTerm::obstacleRow(const Shape& shape, const SampledSignal& points,
                                std::span<const Eigen::Index> grid, int row,
                                TermOutput& out) const {
  const auto clearanceAt = [&](std::size_t g) {
    return signedDistance(shape, pointAt(points, grid[g])).distance - inflation_;
  };
  if (out.withJacobian()) out.jacobian().row(row).setZero();
  if (grid.empty()) {
    out.value()[row] = kInfinity;
    return;
  }
  std::size_t at = 0;  // first smallest, as std::min_element
  double b = clearanceAt(0);
  for (std::size_t g = 1; g < grid.size(); ++g) {
    const double d = clearanceAt(g);
    if (d < b) {
      b = d;
      at = g;
    }
  }
  const auto gradientAt = [&](std::size_t g) {
    return signedDistance(shape, pointAt(points, grid[g])).gradient;
  };
  const bool interior = at > 0 && at + 1 < grid.size();
  const double a = interior ? clearanceAt(at - 1) : 0.0, c = interior ? clearanceAt(at + 1) : 0.0;
  const double curvature = a - 2 * b + c;
  if (minimum_ == Minimum::Sampled || !interior || !(curvature > 0.0)) {
    out.value()[row] = b;
    if (out.withJacobian())
      chain(points, grid[at], gradientAt(at), 1.0, out.jacobian().row(row), false);
    return;
  }
  // m = b - u² / (8 w), u = c - a, w = a - 2b + c: the vertex of the parabola through the three.
  out.value()[row] = b - (c - a) * (c - a) / (8 * curvature);
  if (!out.withJacobian()) return;
  const double u = c - a, w = curvature;
  const double q = u * u / (8 * w * w);
  const double weights[3] = {u / (4 * w) + q, 1.0 - 2.0 * q,
                             -u / (4 * w) + q};  // ∂m/∂a, ∂m/∂b, ∂m/∂c
  for (int i = 0; i < 3; ++i) {
    const std::size_t g = at - 1 + static_cast<std::size_t>(i);
    chain(points, grid[g], gradientAt(g), weights[i], out.jacobian().row(row), true);
  }
}

// ---- SampleClearanceTerm ------------------------------------------------------------------------

SampleClearanceTerm::SampleClearanceTerm(std::vector<Obstacle> obstacles, double point_radius,
                                         double clearance, std::vector<Eigen::Index> samples,
                                         std::span<const double> times)
    : obstacles_(namedObstacles(std::move(obstacles), "sample_clearance")),
      inflation_(inflationOf("sample_clearance", point_radius, clearance)),
      samples_(std::move(samples)) {
  checkIndices("sample_clearance", samples_, static_cast<Eigen::Index>(times.size()));
  for (const Eigen::Index k : samples_) {
    for (const Obstacle& o : obstacles_)
      rows_.add(sampleRowName(o.name, times[static_cast<std::size_t>(k)]), 0.0, kInfinity);
  }
}

void SampleClearanceTerm::evaluate(const SampledSignal& points, TermOutput out) const {
  out.check("sample_clearance", size());
  checkPoints("sample_clearance", points, out);
  checkIndices("sample_clearance", samples_, points.samples());
  int r = 0;
  for (const Eigen::Index k : samples_) {
    const Eigen::Vector3d p = pointAt(points, k);
    for (const Obstacle& o : obstacles_) {
      const SignedDistance d = signedDistance(o.shape, p);
      out.value()[r] = d.distance - inflation_;
      if (out.withJacobian()) chain(points, k, d.gradient, 1.0, out.jacobian().row(r), false);
      ++r;
    }
  }
}

}  // namespace flexplan
