#include "planning/terms/clearance.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace flexplan {
namespace {

using Eigen::MatrixXd;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::VectorXd;

struct RegionCase {
  const char* region;
  Vector3d p;
  double distance;
  Vector3d gradient;
  bool smooth;  // differentiable there: the gradient must match central differences
};

void checkRegions(const Shape& shape, const std::vector<RegionCase>& cases) {
  for (const RegionCase& c : cases) {
    const SignedDistance d = signedDistance(shape, c.p);
    EXPECT_NEAR(d.distance, c.distance, 1e-15) << c.region;
    EXPECT_LT((d.gradient - c.gradient).norm(), 1e-15) << c.region;
    if (!c.smooth) continue;
    for (int i = 0; i < 3; ++i) {
      const Vector3d h = 1e-7 * Vector3d::Unit(i);
      const double fd =
          (signedDistance(shape, c.p + h).distance - signedDistance(shape, c.p - h).distance) /
          2e-7;
      EXPECT_NEAR(d.gradient[i], fd, 1e-7) << c.region << ", axis " << i;
    }
  }
}

TEST(SignedDistance, Sphere) {
  checkRegions(Sphere{Vector3d::Zero(), 1.0},
               {{"outside", {3, 0, 0}, 2.0, {1, 0, 0}, true},
                {"inside", {0, -0.5, 0}, -0.5, {0, -1, 0}, true},
                {"centre: subgradient 0", {0, 0, 0}, -1.0, {0, 0, 0}, false}});
}

TEST(SignedDistance, AlignedBoxFacesEdgesCornersAndInside) {
  const double s = 1.0 / std::sqrt(2.0), t = 1.0 / std::sqrt(3.0);
  checkRegions(AlignedBox{Vector3d::Zero(), Vector3d(1, 2, 3)},
               {{"face", {3, 0, 0}, 2.0, {1, 0, 0}, true},
                {"edge region", {-2, 3, 0}, std::sqrt(2.0), {-s, s, 0}, true},
                {"corner region", {2, 3, -4}, std::sqrt(3.0), {t, t, -t}, true},
                {"inside, nearest face x", {0.5, 0.2, 0.1}, -0.5, {1, 0, 0}, true},
                {"inside, nearest face -z", {0.1, 0.2, -2.8}, -0.2, {0, 0, -1}, true},
                {"inside medial plane: first axis", {0.5, 1.5, 0}, -0.5, {1, 0, 0}, false},
                {"centre: subgradient 0", {0, 0, 0}, -1.0, {0, 0, 0}, false},
                {"on an edge: the first face normal", {1, 2, 0}, 0.0, {1, 0, 0}, false}});
}

TEST(SignedDistance, VerticalCylinderSideCapsRimAndInside) {
  const VerticalCylinder can{Vector2d::Zero(), 1.0, 0.0, 2.0};
  checkRegions(can, {{"side", {3, 0, 1}, 2.0, {1, 0, 0}, true},
                     {"top cap", {0.5, 0, 3}, 1.0, {0, 0, 1}, true},
                     {"bottom cap", {0, 0.5, -1}, 1.0, {0, 0, -1}, true},
                     {"beyond the rim", {4, 0, 6}, 5.0, {0.6, 0, 0.8}, true},
                     {"inside, side nearest", {0, 0.8, 1}, -0.2, {0, 1, 0}, true},
                     {"inside, cap nearest", {0, 0.1, 1.9}, -0.1, {0, 0, 1}, true},
                     {"on the rim", {1, 0, 2}, 0.0, {1, 0, 0}, false}});
  checkRegions(VerticalCylinder{Vector2d(3, 4), 1.0},
               {{"infinite: any height", {0, 0, 100}, 4.0, {-0.6, -0.8, 0}, true},
                {"infinite: axis, subgradient 0", {3, 4, -7}, -1.0, {0, 0, 0}, false}});
}

TEST(SignedDistance, HalfSpaceAndInflatedPoints) {
  const HalfSpace floor{Vector3d::UnitZ(), -1.0};
  checkRegions(floor, {{"above", {5, 5, 2}, 3.0, {0, 0, 1}, true},
                       {"below", {0, 0, -3}, -2.0, {0, 0, 1}, true}});
  EXPECT_EQ(signedDistance(floor, Vector3d(0, 0, 2), 0.5).distance, 2.5);
  EXPECT_EQ(signedDistance(Sphere{Vector3d::Zero(), 1.0}, Vector3d(3, 0, 0), 0.25).distance, 1.75);
}

TEST(ValidateShape, NamesTheProblem) {
  EXPECT_THROW(validateShape(Sphere{Vector3d::Zero(), -1.0}, "o"), std::invalid_argument);
  EXPECT_THROW(validateShape(AlignedBox{Vector3d::Zero(), Vector3d(1, -1, 1)}, "o"),
               std::invalid_argument);
  EXPECT_THROW(validateShape(VerticalCylinder{Vector2d::Zero(), 1.0, 2.0, 1.0}, "o"),
               std::invalid_argument);
  EXPECT_THROW(validateShape(HalfSpace{Vector3d(0, 0, 2), 0.0}, "o"), std::invalid_argument);
  try {
    ClearanceTerm({{Sphere{Vector3d::Zero(), -0.5}, "pillar"}}, 0.0, 0.0);
    FAIL() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind("clearance: obstacle pillar: sphere radius must be >= 0", 0),
        0u)
        << e.what();
  }
  EXPECT_THROW(ClearanceTerm({}, -1.0, 0.0), std::invalid_argument);
}

TEST(ClearanceTerm, RefinedMinimumIsExactForAParabola) {
  // z_k = (t_k - 0.37)² + 0.4 above the floor z = 0, inflated by 0.3: the samples' parabola has its
  // vertex 0.1 at t = 0.37, between samples.
  std::vector<double> times;
  MatrixXd points(3, 9);
  std::vector<MatrixXd> jacobians;
  for (int k = 0; k < 9; ++k) {
    times.push_back(0.1 * k);
    points.col(k) << times.back(), 0.0, std::pow(times.back() - 0.37, 2) + 0.4;
    jacobians.push_back(MatrixXd::Zero(3, 9));
    jacobians.back()(2, k) = 1.0;  // x_k moves z_k
  }
  const std::vector<Eigen::Index> grid{0, 1, 2, 3, 4, 5, 6, 7, 8};
  const SampledSignal signal(times, viewOf(points), jacobians);
  const std::vector<Obstacle> floor{{HalfSpace{Vector3d::UnitZ(), 0.0}, "floor"}};
  TermValue refined, sampled;
  ClearanceTerm(floor, 0.25, 0.05, ClearanceTerm::Minimum::Refined)
      .evaluate(signal, grid, refined.output(1, 9, true));
  ClearanceTerm(floor, 0.25, 0.05, ClearanceTerm::Minimum::Sampled)
      .evaluate(signal, grid, sampled.output(1, 9, true));
  EXPECT_NEAR(refined.value[0], 0.1, 1e-15);
  EXPECT_NEAR(sampled.value[0], 0.0009 + 0.1, 1e-15);
  EXPECT_NEAR(refined.jacobian.sum(), 1.0, 1e-14);  // shifting all samples shifts the vertex
  EXPECT_EQ((refined.jacobian.array() != 0.0).count(),
            3);  // the argmin (t = 0.4) and its neighbours
  EXPECT_EQ(sampled.jacobian(0, 4), 1.0);
  const std::vector<Eigen::Index> none;
  ClearanceTerm(floor, 0.0, 0.0, ClearanceTerm::Minimum::Refined)
      .evaluate(signal, none, refined.output(1, 9, true));
  EXPECT_EQ(refined.value[0], kInfinity);
  EXPECT_EQ(refined.jacobian.norm(), 0.0);
}

// DifferentialDriveProblem::values' refinedMinimum, transcribed.
double refinedMinimum(const std::vector<double>& d) {
  if (d.empty()) return kInfinity;
  const std::size_t k = static_cast<std::size_t>(std::min_element(d.begin(), d.end()) - d.begin());
  if (k == 0 || k + 1 == d.size()) return d[k];
  const double a = d[k - 1], b = d[k], c = d[k + 1];
  const double curvature = a - 2 * b + c;
  if (!(curvature > 0.0)) return b;
  return b - (c - a) * (c - a) / (8 * curvature);
}

TEST(ClearanceTerm, ReproducesTheDifferentialDriveClearanceAndWorkspaceRowsBitForBit) {
  std::mt19937 rng(11);
  std::normal_distribution<double> N(0.0, 1.0);
  const std::vector<std::pair<Vector2d, double>> circles{
      {{1.0, 0.5}, 0.3}, {{-0.5, 1.2}, 0.4}, {{2.0, -1.0}, 0.25}};
  const std::array<double, 4> w{-3.0, 3.5, -2.0, 2.5};  // xmin, xmax, ymin, ymax
  const double footprint = 0.21, margin = 0.05, R = footprint + margin;
  for (const int K : {0, 1, 2, 3, 57, 100}) {
    // A pose history 3 x K (x, y, θ) as DifferentialDriveMotion::pose.
    MatrixXd pose(3, K);
    std::vector<double> times;
    Vector3d p(-2.0, -1.0, 0.3);
    for (int k = 0; k < K; ++k) {
      p += 0.1 * Vector3d(N(rng), N(rng), N(rng));
      pose.col(k) = p;
      times.push_back(0.01 * k);
    }
    const std::vector<Eigen::Index> grid = constraintGrid(K, 0.05, 0.01);
    std::vector<double> expected, d(grid.size());
    for (const auto& [center, radius] : circles) {
      for (std::size_t g = 0; g < grid.size(); ++g)
        d[g] = (pose.col(grid[g]).head<2>() - center).norm() - radius - R;
      expected.push_back(refinedMinimum(d));
    }
    for (int wall = 0; wall < 4; ++wall) {
      for (std::size_t g = 0; g < grid.size(); ++g) {
        const Vector2d q = pose.col(grid[g]).head<2>();
        const double margins[4] = {q.x() - w[0], w[1] - q.x(), q.y() - w[2], w[3] - q.y()};
        d[g] = margins[wall] - R;
      }
      expected.push_back(refinedMinimum(d));
    }
    std::vector<Obstacle> obstacles;
    for (const auto& [center, radius] : circles)
      obstacles.push_back({VerticalCylinder{center, radius}, ""});
    obstacles.push_back({HalfSpace{Vector3d::UnitX(), w[0]}, "workspace_xmin"});
    obstacles.push_back({HalfSpace{-Vector3d::UnitX(), -w[1]}, "workspace_xmax"});
    obstacles.push_back({HalfSpace{Vector3d::UnitY(), w[2]}, "workspace_ymin"});
    obstacles.push_back({HalfSpace{-Vector3d::UnitY(), -w[3]}, "workspace_ymax"});
    const ClearanceTerm term(obstacles, footprint, margin, ClearanceTerm::Minimum::Refined);
    EXPECT_EQ(term.rows().names,
              (std::vector<std::string>{"clearance1", "clearance2", "clearance3", "workspace_xmin",
                                        "workspace_xmax", "workspace_ymin", "workspace_ymax"}));
    EXPECT_EQ(term.rows().lower[0], 0.0);
    EXPECT_EQ(term.rows().upper[6], kInfinity);
    TermValue v;
    term.evaluate(SampledSignal(times, viewOf(pose.topRows(2))), grid,
                  v.output(term.size(), 0, false));
    for (int r = 0; r < term.size(); ++r) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(v.value[r]),
                std::bit_cast<std::uint64_t>(expected[static_cast<std::size_t>(r)]))
          << "K = " << K << ", " << term.rows().names[static_cast<std::size_t>(r)] << ": "
          << v.value[r] << " vs " << expected[static_cast<std::size_t>(r)];
    }
  }
}

TEST(SampleClearanceTerm, RowsAreSampleMajorWithTimes) {
  const std::vector<double> times{0.0, 0.5, 1.0};
  const SampleClearanceTerm term(
      {{Sphere{Vector3d::Zero(), 1.0}, ""}, {HalfSpace{Vector3d::UnitZ(), 0.0}, "floor"}}, 0.1, 0.0,
      {0, 2}, times);
  EXPECT_EQ(term.rows().names,
            (std::vector<std::string>{"clearance1@0", "floor@0", "clearance1@1", "floor@1"}));
  MatrixXd points(3, 3);
  points << 2, 0, 0, 0, 0, 0, 1, 0, 3;
  TermValue v;
  term.evaluate(SampledSignal(times, viewOf(points)), v.output(4, 0, false));
  EXPECT_NEAR(v.value[0], std::sqrt(5.0) - 1.1, 1e-15);
  EXPECT_NEAR(v.value[1], 0.9, 1e-15);
  EXPECT_NEAR(v.value[2], 2.0 - 0.1, 1e-15);
  EXPECT_NEAR(v.value[3], 2.9, 1e-15);
  const MatrixXd four(4, 3);
  EXPECT_THROW(term.evaluate(SampledSignal(times, viewOf(four)), v.output(4, 0, false)),
               std::invalid_argument);
}

}  // namespace
}  // namespace flexplan
