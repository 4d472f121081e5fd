#include "planning/kinds/inspection.hpp"

#include <limits>
#include <stdexcept>

#include <Eigen/SVD>

namespace flexplan {

void InspectionReport::scalar(std::string name, double v, std::string unit) {
  items.push_back({std::move(name), ReportItem::Type::Scalar, Eigen::MatrixXd::Constant(1, 1, v), std::move(unit)});
}

void InspectionReport::vector(std::string name, const Eigen::VectorXd& v, std::string unit) {
  items.push_back({std::move(name), ReportItem::Type::Vector, v, std::move(unit)});
}

void InspectionReport::matrix(std::string name, const Eigen::MatrixXd& m, std::string unit) {
  items.push_back({std::move(name), ReportItem::Type::Matrix, m, std::move(unit)});
}

void InspectionReport::pose(std::string name, const Pose6& p) {
  items.push_back({std::move(name), ReportItem::Type::Pose, p, "m, rad"});
}

const ReportItem& InspectionReport::at(std::string_view name) const {
  std::string names;
  for (const ReportItem& item : items) {
    if (item.name == name) return item;
    names += (names.empty() ? "" : ", ") + item.name;
  }
  throw std::out_of_range("inspection report: no item \"" + std::string(name) + "\" (has: " + names + ")");
}

void addPoseAndJacobian(InspectionReport& report, const Pose6& pose, const Eigen::Matrix3d& rotation,
                        const Eigen::MatrixXd& jacobian) {
  report.pose("pose", pose);
  report.matrix("rotation", rotation);
  report.matrix("jacobian", jacobian);
}

double conditionNumber(const Eigen::MatrixXd& J) {
  if (J.size() == 0) return std::numeric_limits<double>::infinity();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
  const Eigen::VectorXd& s = svd.singularValues();
  const double smallest = s[s.size() - 1];
  return smallest > 0.0 ? s[0] / smallest : std::numeric_limits<double>::infinity();
}

}  // namespace flexplan
