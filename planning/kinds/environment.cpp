#include "planning/kinds/environment.hpp"

#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

Shape shapeOf(const ObstacleSpec& o) {
  switch (o.shape) {
    case ObstacleSpec::Shape::Sphere:
      return Sphere{o.center, o.radius};
    case ObstacleSpec::Shape::Box:
      return AlignedBox{o.center, o.half_extents};
    case ObstacleSpec::Shape::Cylinder:
      break;
  }
  VerticalCylinder c{o.center.head<2>(), o.radius};
  if (o.z_range) {
    c.z_min = o.z_range->first;
    c.z_max = o.z_range->second;
  }
  return c;
}

}  // namespace

void requireClearOfObstacles(const EnvironmentSpec& environment, const Eigen::Vector3d& p, double radius,
                             const std::string& key) {
  for (std::size_t i = 0; i < environment.obstacles.size(); ++i) {
    const double d = signedDistance(shapeOf(environment.obstacles[i]), p, radius).distance;
    if (d < 0.0) {
      throw std::invalid_argument(key + ": inside obstacle " + std::to_string(i + 1) + " (environment.obstacles[" +
                                  std::to_string(i) + "]) by " + std::to_string(-d) + " m (robot radius " +
                                  std::to_string(radius) + " m); no motion from or to here is feasible");
    }
  }
}

std::vector<Obstacle> clearanceObstacles(const EnvironmentSpec& environment) {
  std::vector<Obstacle> out;
  for (std::size_t i = 0; i < environment.obstacles.size(); ++i) {
    out.push_back({shapeOf(environment.obstacles[i]), "clearance" + std::to_string(i + 1)});
  }
  return out;
}

}  // namespace flexplan
