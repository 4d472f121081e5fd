// The hexapod's computed-force control study (not a test, no thresholds): the three controllers
// on the benchmark circle at 1 m/s, a plant-mismatch case, a speed sweep of the circle, and the
// identification of the 24 parameters from an exciting data set with and without force noise.
// Writes into the folder given as the first argument:
//   trajectory-<controller>.csv   the closed-loop runs (columns of goughStewartCfcColumns())
//   sweep.csv                     speed, controller, rms_error, peak_error (m)
//   controllers.csv               controller, plant, rms_error, peak_error (m)
//   identification.csv            name, nominal, noise-free estimate, noisy estimate, std_dev
//   summary.md                    the tables above in Markdown
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "planning/robots/gough_stewart/cfc_simulation.hpp"
#include "planning/robots/gough_stewart/identification.hpp"

namespace {

using namespace flexplan;

const GoughStewartController kControllers[] = {GoughStewartController::JointPd, GoughStewartController::CfcRigid,
                                          GoughStewartController::CfcFriction};

GoughStewartCfcResult run(GoughStewartController c, double speed, double mass_scale, double friction_scale) {
  GoughStewartCfcOptions o;
  o.controller = c;
  o.circle.peak_speed = speed;
  o.plant_mass_scale = mass_scale;
  o.plant_friction_scale = friction_scale;
  return simulateGoughStewartCfc(GoughStewartParams::palidaReconstruction(), o);
}

/// Random states about the home pose (an exciting data set), forces from the full model + noise.
std::vector<GoughStewartMeasurement> excitingData(const GoughStewartModel& model, double noise) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  GoughStewartData data(model);
  std::vector<GoughStewartMeasurement> out(500);
  for (auto& s : out) {
    s.pose << 0.05 * u(rng), 0.05 * u(rng), 0.6 + 0.04 * u(rng), 0.15 * u(rng), 0.15 * u(rng),
        0.15 * u(rng);
    for (int i = 0; i < 6; ++i) {
      s.twist(i) = (i < 3 ? 0.5 : 1.0) * u(rng);
      s.twist_rate(i) = (i < 3 ? 5.0 : 10.0) * u(rng);
    }
    inverseDynamics(model, data, s.pose.head<3>(), goughStewartRotation(s.pose), s.twist, s.twist_rate,
                    s.forces);
    for (int j = 0; j < 6; ++j) s.forces(j) += noise * gauss(rng);
  }
  return out;
}

void controllers(const std::string& dir, std::ofstream& md) {
  std::ofstream csv(dir + "/controllers.csv");
  csv << "controller,plant,rms_error,peak_error\n";
  md << "## Controllers on the 1 m/s circle (r = 0.1 m, 30° inclined, 0.3 s smoothstep ramps)\n\n"
     << "| controller | plant | RMS error [mm] | peak error [mm] |\n|---|---|---|---|\n";
  for (const char* plant : {"exact", "masses x1.2 friction x0.8"}) {
    const bool exact = plant[0] == 'e';
    for (auto c : kControllers) {
      const auto r = run(c, 1.0, exact ? 1.0 : 1.2, exact ? 1.0 : 0.8);
      if (exact) writeGoughStewartCfcCsv(dir + "/trajectory-" + toString(c) + ".csv", r);
      csv << toString(c) << ',' << plant << ',' << r.rms_error << ',' << r.peak_error << '\n';
      char row[256];
      std::snprintf(row, sizeof row, "| %s | %s | %.4g | %.4g |%s\n", toString(c), plant,
                    1e3 * r.rms_error, 1e3 * r.peak_error,
                    r.ok ? "" : (" failed: " + r.message).c_str());
      md << row;
    }
  }
  md << '\n';
}

void sweep(const std::string& dir, std::ofstream& md) {
  std::ofstream csv(dir + "/sweep.csv");
  csv << "speed,controller,rms_error,peak_error\n";
  md << "## Speed sweep (peak error [mm], exact plant)\n\n| speed [m/s] | joint_pd | cfc_rigid | "
        "cfc_friction |\n"
     << "|---|---|---|---|\n";
  for (double v : {0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0}) {
    char row[256];
    std::snprintf(row, sizeof row, "| %.2f |", v);
    md << row;
    for (auto c : kControllers) {
      const auto r = run(c, v, 1.0, 1.0);
      csv << v << ',' << toString(c) << ',' << r.rms_error << ',' << r.peak_error << '\n';
      std::snprintf(row, sizeof row, " %.4g |", 1e3 * r.peak_error);
      md << row;
    }
    md << '\n';
  }
  md << '\n';
}

void identification(const std::string& dir, std::ofstream& md) {
  const GoughStewartModel model(GoughStewartParams::palidaReconstruction());
  const auto exact = identifyGoughStewart(model, excitingData(model, 0.0));
  GoughStewartIdentificationOptions o;
  const double sigma = 2.0;
  o.leg_weights = Vector6d::Constant(1.0 / sigma);
  const auto noisy = identifyGoughStewart(model, excitingData(model, sigma), o);
  std::ofstream csv(dir + "/identification.csv");
  csv << "name,nominal,noise_free,noisy,std_dev\n";
  char row[512];
  std::snprintf(
      row, sizeof row,
      "## Identification (500 random exciting states, 3000 rows; condition number %.4g; noise σ = "
      "2 N)\n\n"
      "| parameter | nominal | noise-free estimate | noisy estimate | std dev | error / std dev |\n"
      "|---|---|---|---|---|---|\n",
      exact.condition_number);
  md << row;
  for (int i = 0; i < kGoughStewartIdentifiedParameters; ++i) {
    const auto& n = exact.names[static_cast<std::size_t>(i)];
    csv << n << ',' << exact.nominal(i) << ',' << exact.estimate(i) << ',' << noisy.estimate(i)
        << ',' << noisy.std_dev(i) << '\n';
    std::snprintf(row, sizeof row, "| %s | %.6g | %.10g | %.6g | %.3g | %.2f |\n", n.c_str(),
                  exact.nominal(i), exact.estimate(i), noisy.estimate(i), noisy.std_dev(i),
                  (noisy.estimate(i) - noisy.nominal(i)) / noisy.std_dev(i));
    md << row;
  }
  const double worst = ((exact.estimate - exact.nominal).cwiseAbs().array() /
                        exact.nominal.cwiseAbs().array().max(1.0))
                           .maxCoeff();
  std::snprintf(row, sizeof row,
                "\nNoise-free: largest relative error %.3g; residual RMS %.3g N.\n", worst,
                exact.residual_rms);
  md << row;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  std::ofstream md(dir + "/summary.md");
  md << "# Computed-force control of the hexapod (reconstructed PaLiDA data)\n\n"
     << "PD on the leg lengths, Kp = 1e5 N/m, Kd = 1e3 N s/m, sample time 0.5 ms with zero-order "
        "hold;\n"
     << "plant: the 19-body model with friction, integrated by CVODES in platform coordinates.\n\n";
  controllers(dir, md);
  sweep(dir, md);
  identification(dir, md);
  return md ? 0 : 1;
}
