#include "planning/robots/gough_stewart/cfc_simulation.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "integrators/ode_system.hpp"

namespace flexplan {
namespace {

constexpr double kPi = 3.14159265358979323846;

void requireRange(double value, bool ok, const char* field, const char* expected) {
  if (!std::isfinite(value) || !ok) {
    throw std::invalid_argument(fmt::format("{}: expected {}, got {}", field, expected, value));
  }
}

// Quintic smoothstep S(τ), its derivative S'(τ) and its integral P(τ) = ∫₀^τ S.
double smoothStep(double x) { return x * x * x * (10.0 + x * (-15.0 + 6.0 * x)); }
double smoothStepRate(double x) { return 30.0 * x * x * (1.0 - x) * (1.0 - x); }
double smoothStepIntegral(double x) { return x * x * x * x * (2.5 + x * (-3.0 + x)); }

double pathLength(const GoughStewartCircle& c) { return 2.0 * kPi * c.radius * c.revolutions; }
double cruiseTime(const GoughStewartCircle& c) {
  return (pathLength(c) - c.peak_speed * c.ramp_time) / c.peak_speed;
}

/// Arc length, path speed and path acceleration at t.
Eigen::Vector3d timeLaw(const GoughStewartCircle& c, double t) {
  const double v = c.peak_speed, tr = c.ramp_time, tc = cruiseTime(c), length = pathLength(c);
  if (t <= 0.0) return Eigen::Vector3d::Zero();
  if (t < tr) {
    const double x = t / tr;
    return {v * tr * smoothStepIntegral(x), v * smoothStep(x), v * smoothStepRate(x) / tr};
  }
  if (t <= tr + tc) return {0.5 * v * tr + v * (t - tr), v, 0.0};
  if (t < 2.0 * tr + tc) {
    const double x = 1.0 - (t - tr - tc) / tr;
    return {length - v * tr * smoothStepIntegral(x), v * smoothStep(x),
            -v * smoothStepRate(x) / tr};
  }
  return {length, 0.0, 0.0};
}

/// E with ω = E (ȧ, ḃ, ċ) for R = Rz(a) Ry(b) Rx(c).
Eigen::Matrix3d eulerRateMap(double a, double b) {
  Eigen::Matrix3d e;
  e.col(0) = Eigen::Vector3d::UnitZ();
  e.col(1) = Eigen::Vector3d(-std::sin(a), std::cos(a), 0.0);
  e.col(2) = Eigen::Vector3d(std::cos(a) * std::cos(b), std::sin(a) * std::cos(b), -std::sin(b));
  return e;
}

/// The plant in platform coordinates with the actuator forces held constant.
class GoughStewartPlantOde final : public OdeSystem {
 public:
  GoughStewartPlantOde(const GoughStewartModel& model, const Vector6d& forces)
      : model_(model), forces_(forces), data_(model) {}
  int size() const override { return 12; }
  void rhs(double /*t*/, const Eigen::Ref<const Eigen::VectorXd>& y,
           Eigen::Ref<Eigen::VectorXd> ydot) override {
    const Vector6d pose = y.head<6>();
    const Vector6d twist = y.tail<6>();
    Vector6d twist_rate;
    if (!forwardDynamics(model_, data_, pose.head<3>(), goughStewartRotation(pose), twist, forces_,
                         twist_rate)) {
      throw std::runtime_error("hexapod plant: singular inverse Jacobian or mass matrix");
    }
    ydot.head<3>() = twist.head<3>();
    ydot.segment<3>(3) = eulerRateMap(pose(3), pose(4)).partialPivLu().solve(twist.tail<3>());
    ydot.tail<6>() = twist_rate;
  }

 private:
  const GoughStewartModel& model_;
  const Vector6d& forces_;
  GoughStewartData data_;
};

void scaleBody(GoughStewartBodyParams& body, double scale) {
  body.mass *= scale;
  for (double& entry : body.inertia) entry *= scale;
}

/// Leg lengths (6) and their rates (6) of the last evaluateKinematics at `twist`.
std::pair<Vector6d, Vector6d> legState(const GoughStewartData& data, const Vector6d& twist) {
  Vector6d l;
  for (int j = 0; j < kGoughStewartLegs; ++j) l(j) = data.legs[static_cast<std::size_t>(j)].q(2);
  return {l, data.inverse_jacobian * twist};
}

struct Sample {
  Vector6d lengths, rates, rigid, friction;
};

/// Desired leg lengths, rates and the model's rigid/friction forces at t.
Sample desiredSample(const GoughStewartModel& model, GoughStewartData& data,
                     const GoughStewartCircle& circle, double t) {
  const GoughStewartDesired d = circleDesired(circle, t);
  const GoughStewartForceSplit split = inverseDynamicsSplit(
      model, data, d.position, Eigen::Matrix3d::Identity(), d.twist, d.twist_rate);
  const auto [l, ld] = legState(data, d.twist);
  return {l, ld, split.inertial + split.gravity, split.friction};
}

Vector6d feedForward(GoughStewartController controller, const Sample& s) {
  switch (controller) {
    case GoughStewartController::JointPd:
      return Vector6d::Zero();
    case GoughStewartController::CfcRigid:
      return s.rigid;
    case GoughStewartController::CfcFriction:
      return s.rigid + s.friction;
  }
  return Vector6d::Zero();
}

void summarize(GoughStewartCfcResult& r) {
  double sum = 0.0;
  for (const Vector6d& e : r.errors) {
    sum += e.squaredNorm();
    r.peak_error = std::max(r.peak_error, e.cwiseAbs().maxCoeff());
  }
  if (!r.errors.empty())
    r.rms_error = std::sqrt(sum / (6.0 * static_cast<double>(r.errors.size())));
}

}  // namespace

const char* toString(GoughStewartController controller) {
  switch (controller) {
    case GoughStewartController::JointPd:
      return "joint_pd";
    case GoughStewartController::CfcRigid:
      return "cfc_rigid";
    case GoughStewartController::CfcFriction:
      return "cfc_friction";
  }
  return "?";
}

const std::vector<std::string>& goughStewartControllerNames() {
  static const std::vector<std::string> names{"joint_pd", "cfc_rigid", "cfc_friction"};
  return names;
}

GoughStewartController goughStewartControllerFromString(const std::string& name) {
  for (GoughStewartController c :
       {GoughStewartController::JointPd, GoughStewartController::CfcRigid, GoughStewartController::CfcFriction}) {
    if (name == toString(c)) return c;
  }
  throw std::invalid_argument(
      fmt::format("controller: expected joint_pd | cfc_rigid | cfc_friction, got '{}'", name));
}

void GoughStewartCircle::validate() const {
  for (int i = 0; i < 3; ++i) {
    requireRange(centre(i), true, "circle.centre", "a finite number");
    requireRange(orientation(i), true, "circle.orientation", "a finite angle");
  }
  requireRange(radius, radius > 0.0, "circle.radius", "> 0 m");
  requireRange(inclination, true, "circle.inclination", "a finite angle");
  requireRange(peak_speed, peak_speed > 0.0, "circle.peak_speed", "> 0 m/s");
  requireRange(ramp_time, ramp_time > 0.0, "circle.ramp_time", "> 0 s");
  requireRange(revolutions, revolutions > 0.0, "circle.revolutions", "> 0");
  requireRange(dwell, dwell >= 0.0, "circle.dwell", ">= 0 s");
  if (cruiseTime(*this) < 0.0) {
    throw std::invalid_argument(
        fmt::format("circle.ramp_time: expected <= path length / peak speed = {} s, got {} s",
                    pathLength(*this) / peak_speed, ramp_time));
  }
}

double GoughStewartCircle::duration() const { return 2.0 * ramp_time + cruiseTime(*this) + dwell; }

GoughStewartDesired circleDesired(const GoughStewartCircle& circle, double t) {
  const Eigen::Vector3d law = timeLaw(circle, t);
  const Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d e2(0.0, std::cos(circle.inclination), std::sin(circle.inclination));
  const double phi = law(0) / circle.radius;
  const Eigen::Vector3d radial = std::cos(phi) * e1 + std::sin(phi) * e2;
  const Eigen::Vector3d tangent = -std::sin(phi) * e1 + std::cos(phi) * e2;
  GoughStewartDesired d;
  d.position = circle.centre + circle.radius * radial;
  Vector6d pose;
  pose << d.position, circle.orientation;
  d.rotation = goughStewartRotation(pose);
  d.twist.head<3>() = law(1) * tangent;
  d.twist_rate.head<3>() = law(2) * tangent - law(1) * law(1) / circle.radius * radial;
  return d;
}

void GoughStewartCfcOptions::validate() const {
  circle.validate();
  requireRange(sample_time, sample_time > 0.0, "sample_time", "> 0 s");
  requireRange(kp, kp >= 0.0, "kp", ">= 0 N/m");
  requireRange(kd, kd >= 0.0, "kd", ">= 0 N s/m");
  requireRange(plant_mass_scale, plant_mass_scale > 0.0, "plant_mass_scale", "> 0");
  requireRange(plant_friction_scale, plant_friction_scale >= 0.0, "plant_friction_scale", ">= 0");
  integrator.validate();
}

GoughStewartParams scaledGoughStewartParams(const GoughStewartParams& params, double mass_scale,
                                       double friction_scale) {
  GoughStewartParams out = params;
  scaleBody(out.platform, mass_scale);
  for (GoughStewartLegParams& leg : out.legs) {
    scaleBody(leg.ring, mass_scale);
    scaleBody(leg.stator, mass_scale);
    scaleBody(leg.slider, mass_scale);
    leg.friction.length_dry *= friction_scale;
    leg.friction.length_viscous *= friction_scale;
    leg.friction.alpha_dry *= friction_scale;
    leg.friction.beta_dry *= friction_scale;
  }
  return out;
}

GoughStewartCfcResult simulateGoughStewartCfc(const GoughStewartParams& params,
                                    const GoughStewartCfcOptions& options) {
  options.validate();
  const GoughStewartModel model(params);
  const GoughStewartModel plant(
      scaledGoughStewartParams(params, options.plant_mass_scale, options.plant_friction_scale));
  GoughStewartData model_data(model), plant_data(plant);
  Vector6d held = Vector6d::Zero();
  GoughStewartPlantOde ode(plant, held);
  const CvodesIntegrator integrator(options.integrator);

  Eigen::VectorXd y = Eigen::VectorXd::Zero(12);
  y.head<3>() = circleDesired(options.circle, 0.0).position;
  y.segment<3>(3) = options.circle.orientation;
  const double ts = options.sample_time;
  const long samples = static_cast<long>(std::floor(options.circle.duration() / ts + 1e-9));
  GoughStewartCfcResult r;
  for (long k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) * ts;
    const Sample want = desiredSample(model, model_data, options.circle, t);
    const Vector6d pose = y.head<6>(), twist = y.tail<6>();
    evaluateKinematics(plant, plant_data, pose.head<3>(), goughStewartRotation(pose));
    const auto [l, ld] = legState(plant_data, twist);
    held = feedForward(options.controller, want) + options.kp * (want.lengths - l) +
           options.kd * (want.rates - ld);
    Vector6d twist_rate = Vector6d::Zero();
    forwardDynamics(plant, plant_data, pose.head<3>(), goughStewartRotation(pose), twist, held,
                    twist_rate);
    r.t.push_back(t);
    r.pose.push_back(pose);
    r.twist.push_back(twist);
    r.twist_rate.push_back(twist_rate);
    r.lengths.push_back(l);
    r.errors.push_back(want.lengths - l);
    r.forces.push_back(held);
    r.rigid.push_back(want.rigid);
    r.friction.push_back(want.friction);
    if (k == samples) break;
    const IntegrationResult step = integrator.integrate(ode, t, y, {t + ts});
    r.integrator_steps += step.stats.steps;
    if (!step.ok()) {
      r.ok = false;
      r.message =
          fmt::format("plant integration failed on [{}, {}] s: {}", t, t + ts, step.message);
      break;
    }
    y = step.states.col(0);
  }
  summarize(r);
  return r;
}

std::vector<std::string> goughStewartCfcColumns() {
  std::vector<std::string> cols{"t",  "x",  "y",  "z",  "a",  "b",  "c",   "vx",  "vy", "vz",
                                "wx", "wy", "wz", "ax", "ay", "az", "dwx", "dwy", "dwz"};
  for (const char* prefix : {"l", "e", "Q", "Qrb", "Qf"}) {
    for (int j = 1; j <= kGoughStewartLegs; ++j) cols.push_back(fmt::format("{}{}", prefix, j));
  }
  return cols;
}

void writeGoughStewartCfcCsv(const std::string& path, const GoughStewartCfcResult& r) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  const auto cols = goughStewartCfcColumns();
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << '\n';
  for (std::size_t k = 0; k < r.t.size(); ++k) {
    out << fmt::format("{:.17g}", r.t[k]);
    for (const Vector6d* v : {&r.pose[k], &r.twist[k], &r.twist_rate[k], &r.lengths[k],
                              &r.errors[k], &r.forces[k], &r.rigid[k], &r.friction[k]}) {
      for (int j = 0; j < 6; ++j) out << fmt::format(",{:.17g}", (*v)(j));
    }
    out << '\n';
  }
  if (!out) throw std::runtime_error("failed writing " + path);
}

}  // namespace flexplan
