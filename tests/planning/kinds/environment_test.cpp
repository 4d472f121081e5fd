// A problem file's environment as clearance obstacles: one named Obstacle per entry with the
// shape its spec describes, and the refusal of a start or goal ball that overlaps an obstacle.
#include "planning/kinds/environment.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <variant>

namespace flexplan {
namespace {

using ::testing::HasSubstr;

ObstacleSpec sphere(const Eigen::Vector3d& center, double radius) {
  ObstacleSpec o;
  o.shape = ObstacleSpec::Shape::Sphere;
  o.center = center;
  o.radius = radius;
  return o;
}

ObstacleSpec box(const Eigen::Vector3d& center, const Eigen::Vector3d& half_extents) {
  ObstacleSpec o;
  o.shape = ObstacleSpec::Shape::Box;
  o.center = center;
  o.half_extents = half_extents;
  return o;
}

ObstacleSpec cylinder(const Eigen::Vector3d& center, double radius) {
  ObstacleSpec o;
  o.shape = ObstacleSpec::Shape::Cylinder;
  o.center = center;
  o.radius = radius;
  return o;
}

/// A sphere, a box, an unbounded cylinder (a wall) and a cylinder with a z extent.
EnvironmentSpec fourObstacles() {
  EnvironmentSpec env;
  env.obstacles.push_back(sphere({1.0, 2.0, 3.0}, 0.5));
  env.obstacles.push_back(box({-1.0, 0.0, 0.5}, {0.2, 0.3, 0.4}));
  env.obstacles.push_back(cylinder({2.0, -1.0, 7.0}, 0.25));
  ObstacleSpec post = cylinder({0.0, 3.0, 0.0}, 0.1);
  post.z_range = std::pair{0.0, 1.5};
  env.obstacles.push_back(post);
  return env;
}

std::string refusal(const EnvironmentSpec& env, const Eigen::Vector3d& p, double radius,
                    const std::string& key) {
  try {
    requireClearOfObstacles(env, p, radius, key);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(ClearanceObstacles, OneNamedObstaclePerEntryWithItsShape) {
  const std::vector<Obstacle> obstacles = clearanceObstacles(fourObstacles());
  ASSERT_EQ(obstacles.size(), 4u);
  EXPECT_EQ(obstacles[0].name, "clearance1");
  EXPECT_EQ(obstacles[3].name, "clearance4");

  const auto* s = std::get_if<Sphere>(&obstacles[0].shape);
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->center, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_EQ(s->radius, 0.5);

  const auto* b = std::get_if<AlignedBox>(&obstacles[1].shape);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(b->center, Eigen::Vector3d(-1.0, 0.0, 0.5));
  EXPECT_EQ(b->half_extents, Eigen::Vector3d(0.2, 0.3, 0.4));

  // A cylinder keeps the centre's (x, y) only; without a z range it is infinite in z.
  const auto* wall = std::get_if<VerticalCylinder>(&obstacles[2].shape);
  ASSERT_NE(wall, nullptr);
  EXPECT_EQ(wall->center, Eigen::Vector2d(2.0, -1.0));
  EXPECT_EQ(wall->radius, 0.25);
  EXPECT_EQ(wall->z_min, -kInfinity);
  EXPECT_EQ(wall->z_max, kInfinity);

  const auto* post = std::get_if<VerticalCylinder>(&obstacles[3].shape);
  ASSERT_NE(post, nullptr);
  EXPECT_EQ(post->z_min, 0.0);
  EXPECT_EQ(post->z_max, 1.5);
}

TEST(ClearanceObstacles, EmptyEnvironmentGivesNoObstacles) {
  EXPECT_TRUE(clearanceObstacles(EnvironmentSpec{}).empty());
}

TEST(RequireClearOfObstacles, ClearPointsPassAndTouchingIsClear) {
  const EnvironmentSpec env = fourObstacles();
  EXPECT_EQ(refusal(env, Eigen::Vector3d(5.0, 5.0, 0.0), 0.3, "start.pose"), "");
  // 0.5 from the sphere's surface with a 0.5 radius: touching, not inside.
  EXPECT_EQ(refusal(env, Eigen::Vector3d(2.0, 2.0, 3.0), 0.5, "start.pose"), "");
  // Above the post's z range: clear although (x, y) is on its axis.
  EXPECT_EQ(refusal(env, Eigen::Vector3d(0.0, 3.0, 2.0), 0.1, "goal.pose"), "");
  EXPECT_EQ(refusal(EnvironmentSpec{}, Eigen::Vector3d::Zero(), 1.0, "start.pose"), "");
}

TEST(RequireClearOfObstacles, OverlapNamesKeyObstacleDepthAndRadius) {
  const EnvironmentSpec env = fourObstacles();
  // 0.05 m outside the wall's surface with a 0.1 m radius: inside by 0.05 m.
  EXPECT_EQ(refusal(env, Eigen::Vector3d(2.3, -1.0, -40.0), 0.1, "goal.pose"),
            "goal.pose: inside obstacle 3 (environment.obstacles[2]) by 0.050000 m (robot radius "
            "0.100000 m); no motion from or to here is feasible");
  // The box's centre: 0.2 deep (nearest face, x) plus the radius.
  const std::string in_box = refusal(env, Eigen::Vector3d(-1.0, 0.0, 0.5), 0.0, "start.pose");
  EXPECT_THAT(in_box,
              HasSubstr("start.pose: inside obstacle 2 (environment.obstacles[1]) by 0.200000 m"));
  // The first overlapped obstacle is named.
  EnvironmentSpec both = env;
  both.obstacles.insert(both.obstacles.begin(), sphere({-1.0, 0.0, 0.5}, 1.0));
  EXPECT_THAT(refusal(both, Eigen::Vector3d(-1.0, 0.0, 0.5), 0.0, "start.pose"),
              HasSubstr("inside obstacle 1 (environment.obstacles[0]) by 1.000000 m"));
}

}  // namespace
}  // namespace flexplan
