#include "planning/robots/h4/h4_accuracy_study.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace flexplan {
namespace {

constexpr double kMm = 1e3;
constexpr double kDeg = 180.0 / M_PI;

std::vector<H4Vector> gridPoses(const H4AccuracySettings& a) {
  std::vector<H4Vector> poses;
  const int n = a.steps;
  auto value = [&](int c, int k) {
    const auto [lo, hi] = a.grid[static_cast<std::size_t>(c)];
    return lo + (hi - lo) * k / (n - 1);
  };
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k)
        for (int l = 0; l < n; ++l)
          poses.emplace_back(value(0, i), value(1, j), value(2, k), value(3, l));
  return poses;
}

std::vector<H4Vector> randomPoses(const H4AccuracySettings& a, int samples, std::mt19937_64& rng) {
  std::vector<H4Vector> poses;
  for (int s = 0; s < samples; ++s) {
    H4Vector X;
    for (int c = 0; c < 4; ++c) {
      const auto [lo, hi] = a.grid[static_cast<std::size_t>(c)];
      X[c] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    poses.push_back(X);
  }
  return poses;
}

std::vector<H4Vector> queryPoses(const ProblemSpec& spec, const H4Model& nominal,
                                 const AccuracyQuery& query, std::mt19937_64& rng) {
  const H4AccuracySettings& a = h4Spec(spec).accuracy;
  if (query.grid) return gridPoses(a);
  if (query.samples > 0) return randomPoses(a, query.samples, rng);
  if (!query.q)
    throw std::invalid_argument("accuracy: expected one of --grid, --samples N, --q for an h4");
  if (query.q->size() != 4)
    throw std::invalid_argument("--q: expected 4 values (one per motor), got " +
                                std::to_string(query.q->size()));
  H4Vector X = h4Pose(spec.start_pose, "start.pose");
  H4Data data;
  const H4Status status = nominal.forwardKinematics(*query.q, X, data);
  if (status != H4Status::Ok)
    throw std::invalid_argument(std::string("--q: forward kinematics: ") + toString(status));
  return {X};
}

// Per-robot statistics of one error channel: average, peak-to-peak, sum of squares, mean |e|.
Eigen::Vector4d channelStats(const Eigen::VectorXd& e) {
  return {e.mean(), e.maxCoeff() - e.minCoeff(), e.squaredNorm(), e.cwiseAbs().mean()};
}

struct RobotErrors {
  Eigen::MatrixXd usual, redundant;  ///< poses x 5: x, y, z [mm], θ [deg], combined [mm]
};

// Rows of the summary table: the robots' mean of each channel's statistics (usual | redundant).
Eigen::MatrixXd summary(const std::vector<RobotErrors>& robots) {
  Eigen::MatrixXd table = Eigen::MatrixXd::Zero(5, 8);
  for (const RobotErrors& r : robots) {
    for (int c = 0; c < 5; ++c) {
      table.block(c, 0, 1, 4) += channelStats(r.usual.col(c)).transpose();
      table.block(c, 4, 1, 4) += channelStats(r.redundant.col(c)).transpose();
    }
  }
  return table / static_cast<double>(robots.size());
}

void addMetrics(const std::vector<RobotErrors>& robots, const Eigen::VectorXd& factors,
                double lever_mm, AccuracyReport& report) {
  double q_usual = 0, q_red = 0, th_usual = 0, th_red = 0, pos_usual = 0, pos_red = 0,
         bias_ratio = 0;
  double worst = kInfinity, best = -kInfinity;
  for (const RobotErrors& r : robots) {
    const double u = r.usual.col(4).squaredNorm(), v = r.redundant.col(4).squaredNorm();
    q_usual += u;
    q_red += v;
    worst = std::min(worst, 1 - v / u);
    best = std::max(best, 1 - v / u);
    th_usual += r.usual.col(3).squaredNorm();
    th_red += r.redundant.col(3).squaredNorm();
    pos_usual += r.usual.leftCols(3).squaredNorm();
    pos_red += r.redundant.leftCols(3).squaredNorm();
    bias_ratio += r.redundant.col(3).mean() / r.usual.col(3).mean();
  }
  const double n = static_cast<double>(robots.size());
  report.metrics = {{"robots", n},
                    {"poses", static_cast<double>(robots.front().usual.rows())},
                    {"theta_lever_mm", lever_mm},
                    {"quadratic_error_usual_mm2", q_usual / n},
                    {"quadratic_error_redundant_mm2", q_red / n},
                    {"quadratic_error_fall_percent", 100 * (1 - q_red / q_usual)},
                    {"quadratic_error_fall_min_percent", 100 * worst},
                    {"quadratic_error_fall_max_percent", 100 * best},
                    {"position_quadratic_error_fall_percent", 100 * (1 - pos_red / pos_usual)},
                    {"theta_quadratic_error_fall_percent", 100 * (1 - th_red / th_usual)},
                    {"theta_bias_factor_seen", bias_ratio / n},
                    {"theta_rms_factor_seen", std::sqrt(th_red / th_usual)},
                    {"theta_bias_factor_predicted_mean", factors.mean()},
                    {"theta_bias_factor_predicted_min", factors.minCoeff()},
                    {"theta_bias_factor_predicted_max", factors.maxCoeff()}};
}

AccuracyTable statisticsTable(const std::vector<RobotErrors>& robots) {
  AccuracyTable t;
  t.name = "table";
  t.title =
      "Static error, usual vs redundant joint control (mean over the robots of each robot's "
      "statistics)";
  t.columns = {"dof",
               "usual average",
               "usual peak-to-peak",
               "usual sum of squares",
               "usual average abs",
               "redundant average",
               "redundant peak-to-peak",
               "redundant sum of squares",
               "redundant average abs"};
  t.row_labels = {"x [mm]", "y [mm]", "z [mm]", "theta [deg]", "rms [mm]"};
  t.values = summary(robots);
  return t;
}

}  // namespace

AccuracyReport h4AccuracyStudy(const ProblemSpec& spec, const AccuracyQuery& query) {
  query.validate();
  const H4RobotSpec& robot = h4Spec(spec);
  const H4AccuracySettings& a = robot.accuracy;
  a.errors.validate();
  robot.sensor.validate();
  const H4Model nominal(robot.params);
  std::mt19937_64 rng(query.seed.value_or(a.seed));
  const std::vector<H4Vector> poses = queryPoses(spec, nominal, query, rng);
  const int robots = query.robots.value_or(a.robots);
  const auto P = static_cast<Eigen::Index>(poses.size());
  const double lever_mm = a.theta_lever * kMm;

  AccuracyReport report;
  report.samples.name = "samples";
  report.samples.columns = {"robot",
                            "pose",
                            "x",
                            "y",
                            "z",
                            "theta",
                            "usual_ex_mm",
                            "usual_ey_mm",
                            "usual_ez_mm",
                            "usual_etheta_deg",
                            "redundant_ex_mm",
                            "redundant_ey_mm",
                            "redundant_ez_mm",
                            "redundant_etheta_deg",
                            "theta_bias_factor"};
  report.samples.values.resize(robots * P, 14);
  std::vector<RobotErrors> all;
  Eigen::VectorXd factors(P);
  for (int r = 0; r < robots; ++r) {
    const H4Model real(perturbedParams(robot.params, drawErrors(a.errors, rng)));
    RobotErrors errors{Eigen::MatrixXd(P, 5), Eigen::MatrixXd(P, 5)};
    for (Eigen::Index k = 0; k < P; ++k) {
      const H4Vector& X = poses[static_cast<std::size_t>(k)];
      H4Vector e[2];
      for (int mode = 0; mode < 2; ++mode) {
        const H4SteadyState s = steadyState(nominal, real, X, mode == 1, robot.sensor);
        if (s.status != H4Status::Ok) {
          throw std::invalid_argument("accuracy: pose " + std::to_string(k) + " of robot " +
                                      std::to_string(r) + ": " + toString(s.status));
        }
        factors[k] = 1.0 / (1.0 + s.j_norm2);
        e[mode] << s.error.head<3>() * kMm, s.error[3] * kDeg;
        Eigen::MatrixXd& out = mode == 0 ? errors.usual : errors.redundant;
        out.block(k, 0, 1, 4) = e[mode].transpose();
        out(k, 4) = std::sqrt(e[mode].head<3>().squaredNorm() + std::pow(lever_mm * s.error[3], 2));
      }
      const Eigen::Index row = r * P + k;
      report.samples.row_labels.push_back(std::to_string(r));
      report.samples.values.row(row) << static_cast<double>(k), X.transpose(), e[0].transpose(),
          e[1].transpose(), factors[k];
    }
    all.push_back(std::move(errors));
  }
  report.tables.push_back(statisticsTable(all));
  addMetrics(all, factors, lever_mm, report);
  report.notes = {
      "geometric errors drawn uniformly per robot: arms, forearms, motor radii, nacelle half "
      "spacing",
      "steady state of PD joint control with gravity compensation solved statically (no transient)",
      "rms row: sqrt(dx^2 + dy^2 + dz^2 + (lever * dtheta)^2) in mm; quadratic error = its sum of "
      "squares",
      "set-points and settled joints rounded to encoder counts; theta read through the gripper "
      "gear"};
  return report;
}

}  // namespace flexplan
