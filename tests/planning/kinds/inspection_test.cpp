// The inspection verbs' report: items in print order with their types, values and units, lookup
// by name (listing the names when absent), the common kinematics items, and condition numbers.
#include "planning/kinds/inspection.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

namespace flexplan {
namespace {

TEST(InspectionReport, ItemsKeepOrderTypeValueAndUnit) {
  InspectionReport report;
  report.scalar("mass", 2.5, "kg");
  report.vector("q", Eigen::Vector3d(0.1, 0.2, 0.3), "rad");
  report.matrix("M", Eigen::Matrix2d{{1.0, 2.0}, {3.0, 4.0}});
  Pose6 p;
  p << 1, 2, 3, 0.1, 0.2, 0.3;
  report.pose("tool", p);

  ASSERT_EQ(report.items.size(), 4u);
  EXPECT_EQ(report.items[0].name, "mass");
  EXPECT_EQ(report.items[0].type, ReportItem::Type::Scalar);
  EXPECT_EQ(report.items[0].value.rows(), 1);
  EXPECT_EQ(report.items[0].value.cols(), 1);
  EXPECT_EQ(report.items[0].value(0, 0), 2.5);
  EXPECT_EQ(report.items[0].unit, "kg");

  EXPECT_EQ(report.items[1].type, ReportItem::Type::Vector);
  EXPECT_EQ(report.items[1].value.rows(), 3);
  EXPECT_EQ(report.items[1].value.cols(), 1);
  EXPECT_EQ(report.items[1].value(2, 0), 0.3);
  EXPECT_EQ(report.items[1].unit, "rad");

  EXPECT_EQ(report.items[2].type, ReportItem::Type::Matrix);
  EXPECT_EQ(report.items[2].value(1, 0), 3.0);
  EXPECT_EQ(report.items[2].unit, "");

  EXPECT_EQ(report.items[3].type, ReportItem::Type::Pose);
  EXPECT_EQ(report.items[3].value, Eigen::MatrixXd(p));
  EXPECT_EQ(report.items[3].unit, "m, rad");
}

TEST(InspectionReport, AtFindsByNameAndListsTheNamesWhenAbsent) {
  InspectionReport report;
  report.scalar("a", 1.0);
  report.scalar("b", 2.0);
  report.scalar("a", 3.0);  // the first of equal names wins
  EXPECT_EQ(report.at("b").value(0, 0), 2.0);
  EXPECT_EQ(report.at("a").value(0, 0), 1.0);
  try {
    report.at("c");
    FAIL() << "expected std::out_of_range";
  } catch (const std::out_of_range& e) {
    EXPECT_EQ(std::string(e.what()), "inspection report: no item \"c\" (has: a, b, a)");
  }
  EXPECT_THROW(InspectionReport{}.at("a"), std::out_of_range);
}

TEST(AddPoseAndJacobian, AddsPoseRotationAndJacobianInOrder) {
  InspectionReport report;
  report.scalar("before", 0.0);
  Pose6 pose;
  pose << 0.5, -0.25, 1.0, 0.3, 0.0, 0.0;
  const Eigen::Matrix3d rotation{
      {std::cos(0.3), -std::sin(0.3), 0.0}, {std::sin(0.3), std::cos(0.3), 0.0}, {0.0, 0.0, 1.0}};
  const Eigen::MatrixXd jacobian = Eigen::MatrixXd::NullaryExpr(
      6, 4, [](Eigen::Index i, Eigen::Index j) { return static_cast<double>(10 * i + j); });
  addPoseAndJacobian(report, pose, rotation, jacobian);
  ASSERT_EQ(report.items.size(), 4u);
  EXPECT_EQ(report.items[1].name, "pose");
  EXPECT_EQ(report.items[2].name, "rotation");
  EXPECT_EQ(report.items[3].name, "jacobian");
  EXPECT_EQ(report.at("pose").type, ReportItem::Type::Pose);
  EXPECT_EQ(report.at("pose").value, Eigen::MatrixXd(pose));
  EXPECT_EQ(report.at("rotation").type, ReportItem::Type::Matrix);
  EXPECT_EQ(report.at("rotation").value, Eigen::MatrixXd(rotation));
  EXPECT_EQ(report.at("jacobian").type, ReportItem::Type::Matrix);
  ASSERT_EQ(report.at("jacobian").value.rows(), 6);
  ASSERT_EQ(report.at("jacobian").value.cols(), 4);
  EXPECT_EQ(report.at("jacobian").value(5, 3), 53.0);
}

TEST(ConditionNumber, IsTheRatioOfExtremeSingularValues) {
  EXPECT_DOUBLE_EQ(conditionNumber(Eigen::Vector3d(4.0, -0.5, 2.0).asDiagonal().toDenseMatrix()),
                   8.0);
  EXPECT_DOUBLE_EQ(conditionNumber(Eigen::Matrix2d{{0.0, 1.0}, {-1.0, 0.0}}), 1.0);  // a rotation
  // Wide 2 x 3: singular values of [[3, 0, 0], [0, 0, 1.5]] are 3 and 1.5.
  EXPECT_DOUBLE_EQ(conditionNumber(Eigen::MatrixXd{{3.0, 0.0, 0.0}, {0.0, 0.0, 1.5}}), 2.0);
  // Invariant under an orthogonal change of basis: [[1, 1], [1, -1]] / √2 · diag(5, 1).
  const Eigen::Matrix2d q = Eigen::Matrix2d{{1.0, 1.0}, {1.0, -1.0}} / std::sqrt(2.0);
  EXPECT_NEAR(conditionNumber(q * Eigen::Vector2d(5.0, 1.0).asDiagonal()), 5.0, 1e-12);
}

TEST(ConditionNumber, IsInfiniteForRankDeficientOrEmpty) {
  EXPECT_EQ(conditionNumber(Eigen::Vector2d(2.0, 0.0).asDiagonal().toDenseMatrix()), kInfinity);
  // A joint that does not move the point: a zero column of a 6 x 3 Jacobian.
  Eigen::MatrixXd J = Eigen::MatrixXd::NullaryExpr(6, 3, [](Eigen::Index i, Eigen::Index j) {
    return std::sin(static_cast<double>(3 * i + j + 1));
  });
  J.col(1).setZero();
  EXPECT_EQ(conditionNumber(J), kInfinity);
  EXPECT_EQ(conditionNumber(Eigen::MatrixXd::Zero(3, 3)), kInfinity);
  EXPECT_EQ(conditionNumber(Eigen::MatrixXd(0, 0)), kInfinity);
}

}  // namespace
}  // namespace flexplan
