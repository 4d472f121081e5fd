// The solver registry: early spec checks, dispatch by name to every back-end, and what generic
// code asks it (abilities, the formulation, gradients, threads, lifted limits) per back-end.
#include "planning/solvers/solver_registry.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "planning/solvers/nlopt_solver.hpp"
#include "planning/solvers/pagmo_solver.hpp"
#include "support/test_problems.hpp"

namespace flexplan {
namespace {

using ::testing::HasSubstr;
using testing::Simple;

/// A spec by name and options (the other fields at their defaults).
SolverSpec specOf(const std::string& name, OptionMap options = {}) {
  SolverSpec spec;
  spec.name = name;
  spec.options = std::move(options);
  return spec;
}

std::string validationError(const SolverSpec& spec) {
  try {
    validateSolverSpec(spec);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

TEST(SolverSpec, ValidateAcceptsGoodSpecs) {
  EXPECT_EQ(validationError(specOf("ipopt", {{"max_iter", 10L}, {"tol", 1e-7}})), "");
  EXPECT_EQ(validationError(specOf("nlopt:LD_SLSQP", {{"maxeval", 100L}})), "");
  EXPECT_EQ(validationError(specOf("nlopt:AUGLAG:LD_LBFGS")), "");
  EXPECT_EQ(validationError(
                specOf("ga", {{"population", 10L}, {"crossover", std::string("single_point")}})),
            "");
}

TEST(SolverSpec, ValidateNamesWhatIsWrong) {
  EXPECT_NE(validationError(specOf("simplex")).find("ipopt"), std::string::npos);
  EXPECT_NE(validationError(specOf("nlopt:LD_NOPE")).find("LD_NOPE"), std::string::npos);
  EXPECT_NE(validationError(specOf("ipopt", {{"no_such_option", 1L}})).find("no_such_option"),
            std::string::npos);
  EXPECT_NE(validationError(specOf("nlopt:LN_COBYLA", {{"maxevals", 1L}})).find("maxevals"),
            std::string::npos);
  EXPECT_NE(validationError(specOf("ga", {{"population", 1L}})).find("population"),
            std::string::npos);
  SolverSpec negative = specOf("ipopt");
  negative.max_violation = -1.0;
  EXPECT_NE(validationError(negative).find("max_violation"), std::string::npos);
}

TEST(Solve, UnknownNameThrowsListingValidNames) {
  const Simple p;
  try {
    solve(p, specOf("simplex"));
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("simplex"), std::string::npos);
    EXPECT_NE(what.find("ipopt"), std::string::npos);
    EXPECT_NE(what.find("ga"), std::string::npos);
    EXPECT_NE(what.find("LD_SLSQP"), std::string::npos);
  }
  EXPECT_THROW(solve(p, specOf("nlopt:XX_NONE")), std::invalid_argument);
}

TEST(Solve, DispatchesToEveryBackEnd) {
  const Simple p;
  for (const char* name : {"ipopt", "nlopt:LD_SLSQP", "nlopt:LN_COBYLA", "ga"}) {
    SolverSpec spec = specOf(name);
    if (spec.name == "ga") spec.options = {{"generations", 60L}, {"threads", 1L}};
    const SolveResult r = solve(p, spec);
    EXPECT_EQ(r.optimizer, name);
    EXPECT_TRUE(isSuccess(r.status)) << name << ": " << r.message;
    EXPECT_NEAR(r.objective, 0.5, spec.name == "ga" ? 0.05 : 1e-5) << name;
    EXPECT_GT(r.evaluations, 0) << name;
  }
}

// --------------------------------------------------------------------------------------------
// What generic code asks the registry.

/// The abilities as {uses_gradients, prefers_epigraph, handles_equalities, stochastic, batch}.
std::vector<bool> abilities(const std::string& name) {
  const SolverAbilities a = solverAbilities(name);
  return {a.uses_gradients, a.prefers_epigraph, a.handles_equalities, a.stochastic,
          a.batch_evaluations};
}

TEST(SolverAbilities, FollowTheBackEndAndTheAlgorithm) {
  using A = std::vector<bool>;
  EXPECT_EQ(abilities("ipopt"), (A{true, false, true, false, false}));
  EXPECT_EQ(abilities("ga"), (A{false, false, true, true, true}));
  EXPECT_EQ(abilities("nlopt:LD_SLSQP"), (A{true, true, true, false, false}));
  EXPECT_EQ(abilities("nlopt:LD_MMA"), (A{true, true, false, false, false}));  // inequalities only
  EXPECT_EQ(abilities("nlopt:LN_COBYLA"), (A{false, false, true, false, false}));
  EXPECT_EQ(abilities("nlopt:GN_ISRES"), (A{false, false, true, true, false}));
  // A gradient local optimizer makes the whole name a gradient one.
  EXPECT_EQ(abilities("nlopt:AUGLAG:LD_LBFGS"), (A{true, true, true, false, false}));
  EXPECT_EQ(abilities("nlopt:G_MLSL_LDS:LD_MMA"), (A{true, true, false, true, false}));
  // A hybrid: gradients from its local stage, the posing from its global one, stochastic if
  // either is.
  EXPECT_EQ(abilities("hybrid:ga+nlopt:LD_SLSQP"), (A{true, false, true, true, false}));
  EXPECT_EQ(abilities("hybrid:nlopt:LD_SLSQP+nlopt:LN_COBYLA"),
            (A{false, true, true, false, false}));
  EXPECT_EQ(abilities("hybrid:ga+nlopt:LD_MMA"), (A{true, false, false, true, false}));
  if (pagmoAvailable()) {
    EXPECT_EQ(abilities("pagmo:de"), (A{false, false, true, true, false}));
    EXPECT_THROW(solverAbilities("pagmo:nope"), std::invalid_argument);
  }
}

TEST(SolverAbilities, UnknownNamesThrow) {
  for (const char* name :
       {"simplex", "nlopt:", "nlopt:XX_NONE", "IPOPT", "hybrid:ga", "hybrid:ga+simplex"}) {
    EXPECT_THROW(solverAbilities(name), std::invalid_argument) << name;
  }
}

TEST(SolverBackends, AreRegisteredInOrderAndFoundByName) {
  std::vector<std::string> families;
  for (const SolverBackend& b : solverBackends()) families.push_back(b.family);
  std::vector<std::string> expected{"ipopt", "nlopt", "ga", "hybrid"};
  if (pagmoAvailable()) expected.push_back("pagmo");
  EXPECT_EQ(families, expected);
  EXPECT_EQ(solverBackend("nlopt:LD_MMA").family, "nlopt");
  EXPECT_EQ(solverBackend("nlopt:LD_MMA").pattern, "nlopt:<ALGORITHM>");
  EXPECT_EQ(solverBackend("hybrid:ga+ipopt").family, "hybrid");
  try {
    solverBackend("nlopt");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(),
                HasSubstr("unknown optimizer 'nlopt'; valid names: ipopt, ga, nlopt:<ALGORITHM>"));
    EXPECT_THAT(e.what(), HasSubstr("hybrid:<GLOBAL>+<LOCAL>"));
  }
}

TEST(FormulationFor, SmoothPeaksForSolversThatPreferTheEpigraph) {
  EXPECT_TRUE(formulationFor("nlopt:LD_SLSQP").smooth_peaks);
  EXPECT_TRUE(formulationFor("nlopt:AUGLAG:LD_LBFGS").smooth_peaks);
  EXPECT_FALSE(formulationFor("ipopt").smooth_peaks);  // its log barrier stalls on those rows
  EXPECT_FALSE(formulationFor("ga").smooth_peaks);
  EXPECT_FALSE(formulationFor("nlopt:LN_COBYLA").smooth_peaks);
  EXPECT_FALSE(formulationFor("hybrid:ga+nlopt:LD_SLSQP").smooth_peaks);
  EXPECT_THROW(formulationFor("simplex"), std::invalid_argument);
}

TEST(UsesGradients, GradientBackEndsAndAlgorithmsOnly) {
  EXPECT_TRUE(usesGradients("ipopt"));
  EXPECT_TRUE(usesGradients("nlopt:LD_SLSQP"));
  EXPECT_TRUE(usesGradients("nlopt:GD_MLSL"));
  EXPECT_TRUE(usesGradients("nlopt:AUGLAG:LD_LBFGS"));
  EXPECT_TRUE(usesGradients("hybrid:ga+ipopt"));
  EXPECT_FALSE(usesGradients("ga"));
  EXPECT_FALSE(usesGradients("nlopt:LN_COBYLA"));
  EXPECT_FALSE(usesGradients("nlopt:AUGLAG:LN_BOBYQA"));
  EXPECT_FALSE(usesGradients("hybrid:ipopt+ga"));
  // A name no back-end takes is not a gradient solver (no throw).
  EXPECT_FALSE(usesGradients("simplex"));
  EXPECT_FALSE(usesGradients("nlopt:"));
}

TEST(SetSolverThreads, SetsEachBackEndsThreadOption) {
  SolverSpec ipopt = specOf("ipopt");
  setSolverThreads(ipopt, 4);
  EXPECT_EQ(ipopt.options, (OptionMap{{"fd_threads", 4L}}));
  SolverSpec nlopt = specOf("nlopt:LD_SLSQP", {{"maxeval", 10L}});
  setSolverThreads(nlopt, 3);
  EXPECT_EQ(nlopt.options, (OptionMap{{"fd_threads", 3L}, {"maxeval", 10L}}));
  SolverSpec ga = specOf("ga", {{"threads", 8L}});
  runSingleThreaded(ga);
  EXPECT_EQ(ga.options, (OptionMap{{"threads", 1L}}));
  // A hybrid sets both stages under their prefixes and keeps its own options.
  SolverSpec hybrid =
      specOf("hybrid:ga+nlopt:LD_SLSQP", {{"starts", 2L}, {"global.generations", 5L}});
  setSolverThreads(hybrid, 2);
  EXPECT_EQ(hybrid.options, (OptionMap{{"global.generations", 5L},
                                       {"global.threads", 2L},
                                       {"local.fd_threads", 2L},
                                       {"starts", 2L}}));
  SolverSpec unknown = specOf("simplex");
  EXPECT_THROW(setSolverThreads(unknown, 2), std::invalid_argument);
}

TEST(LiftSolverLimits, LiftsEachBackEndsOwnLimits) {
  SolverSpec ipopt = specOf("ipopt", {{"max_iter", 10L}});
  liftSolverLimits(ipopt);
  EXPECT_EQ(ipopt.options, (OptionMap{{"max_iter", 100000000L}}));
  SolverSpec ga = specOf("ga", {{"generations", 10L}, {"population", 20L}});
  liftSolverLimits(ga);
  EXPECT_EQ(ga.options, (OptionMap{{"generations", 1000000000L}, {"population", 20L}}));
  SolverSpec nlopt = specOf("nlopt:LN_COBYLA", {{"maxeval", 50L}, {"maxtime", 2.0}});
  liftSolverLimits(nlopt);
  EXPECT_EQ(nlopt.options, (OptionMap{{"maxeval", 0L}, {"maxtime", 0.0}}));  // 0: no limit
  // A hybrid's global stage keeps its budget; only the local stage runs until stopped.
  SolverSpec hybrid =
      specOf("hybrid:ga+nlopt:LD_SLSQP", {{"global.generations", 5L}, {"local.maxeval", 30L}});
  liftSolverLimits(hybrid);
  EXPECT_EQ(hybrid.options,
            (OptionMap{{"global.generations", 5L}, {"local.maxeval", 0L}, {"local.maxtime", 0.0}}));
  SolverSpec unknown = specOf("simplex");
  EXPECT_THROW(liftSolverLimits(unknown), std::invalid_argument);
}

TEST(LiftSolverLimits, LiftedSpecsStillValidate) {
  for (const char* name : {"ipopt", "ga", "nlopt:LD_SLSQP", "hybrid:ga+nlopt:LD_SLSQP"}) {
    SolverSpec spec = specOf(name);
    liftSolverLimits(spec);
    setSolverThreads(spec, 2);
    EXPECT_NO_THROW(validateSolverSpec(spec)) << name;
  }
}

}  // namespace
}  // namespace flexplan

namespace flexplan {
namespace {

// Rosenbrock's curved valley: min (1 - x0)² + 100 (x1 - x0²)², start (-1.2, 1), box [-5, 5]²;
// minimum (1, 1), f = 0. With `disk`, also x0² + x1² <= 1: the minimum (0.7864, 0.6177),
// f = 0.04567, lies on the circle (multiplier > 0).
class Valley final : public NlpProblem {
 public:
  bool disk = false;
  std::string name() const override { return disk ? "rosenbrock-disk" : "rosenbrock"; }
  int numVariables() const override { return 2; }
  int numConstraints() const override { return disk ? 1 : 0; }
  Eigen::VectorXd lowerBounds() const override { return Eigen::Vector2d(-5, -5); }
  Eigen::VectorXd upperBounds() const override { return Eigen::Vector2d(5, 5); }
  Eigen::VectorXd startPoint() const override { return Eigen::Vector2d(-1.2, 1); }
  Eigen::VectorXd constraintUpper() const override { return Eigen::VectorXd::Ones(numConstraints()); }
  bool providesGradients() const override { return true; }
  void evaluate(const Eigen::VectorXd& x, bool want_gradients, NlpEvaluation& out) const override {
    const double r = x[1] - x[0] * x[0];
    out.objective = std::pow(1 - x[0], 2) + 100 * r * r;
    out.constraints = Eigen::VectorXd::Constant(numConstraints(), x.squaredNorm());
    if (!want_gradients) return;
    out.has_gradients = true;
    out.gradient = Eigen::Vector2d(-2 * (1 - x[0]) - 400 * x[0] * r, 200 * r);
    out.jacobian = 2 * x.transpose().replicate(numConstraints(), 1);
  }
};

/// The valley solved by `name` with one loosened stopping option.
SolveResult valleyRun(bool disk, const std::string& name, OptionMap options = {}) {
  Valley p;
  p.disk = disk;
  return solve(p, specOf(name, std::move(options)));
}

// Loose x or f tolerances stop these derivative-free methods on the valley's floor, far from
// the minimum, where NLopt still reports XTOL/FTOL_REACHED (or SUCCESS).
TEST(SolveKkt, DerivativeFreeStopsOffTheMinimumAreStalled) {
  const std::vector<std::pair<std::string, OptionMap>> cases = {
      {"nlopt:LN_COBYLA", {{"xtol_rel", 1e-3}}},      // f ≈ 5.07, residual ≈ 8e-3
      {"nlopt:LN_BOBYQA", {{"ftol_rel", 1e-3}}},      // f ≈ 3.92, residual ≈ 7e-3
      {"nlopt:LN_NELDERMEAD", {{"xtol_rel", 1e-2}}},  // f ≈ 0.015, residual ≈ 7e-3
  };
  for (const auto& [name, options] : cases) {
    const SolveResult r = valleyRun(false, name, options);
    EXPECT_EQ(r.status, SolveStatus::Stalled) << name << ": " << r.message;
    EXPECT_FALSE(isSuccess(r.status));
    EXPECT_GT(r.objective, 1e-2) << name;
    ASSERT_TRUE(r.kkt_residual) << name;
    EXPECT_GT(*r.kkt_residual, 1e-3) << name;
    EXPECT_THAT(r.message, HasSubstr("NLopt: "));  // the back-end's own reason stays
    EXPECT_THAT(r.message, HasSubstr("KKT residual"));
    EXPECT_THAT(r.message, HasSubstr("kkt_tolerance"));
  }
  const SolveResult disk = valleyRun(true, "nlopt:LN_COBYLA", {{"xtol_rel", 1e-3}});  // f ≈ 0.215
  EXPECT_EQ(disk.status, SolveStatus::Stalled) << disk.message;
}

TEST(SolveKkt, GradientMethodsAreSolvedAtTheTrueMinimum) {
  for (const char* name : {"nlopt:LD_SLSQP", "ipopt"}) {
    const SolveResult r = valleyRun(false, name);
    ASSERT_EQ(r.status, SolveStatus::Solved) << name << ": " << r.message;
    EXPECT_NEAR(r.objective, 0.0, 1e-8) << name;
    ASSERT_TRUE(r.kkt_residual);
    EXPECT_LT(*r.kkt_residual, 1e-6) << name;
  }
}

TEST(SolveKkt, AMinimumOnAnActiveConstraintIsSolved) {
  for (const char* name : {"nlopt:LD_SLSQP", "ipopt", "nlopt:LN_COBYLA"}) {
    const SolveResult r = valleyRun(true, name);
    ASSERT_EQ(r.status, SolveStatus::Solved) << name << ": " << r.message;
    EXPECT_NEAR(r.objective, 0.0456748, 1e-5) << name;
    EXPECT_THAT(r.message, HasSubstr("1 active")) << name;
    EXPECT_LT(*r.kkt_residual, 1e-4) << name;
  }
}

TEST(SolveKkt, TheToleranceDecides) {
  Valley p;
  SolverSpec spec = specOf("nlopt:LN_COBYLA", {{"xtol_rel", 1e-3}});
  spec.kkt_tolerance = 0.1;
  EXPECT_EQ(solve(p, spec).status, SolveStatus::Solved);
  spec.kkt_tolerance = 0.0;
  EXPECT_THAT(validationError(spec), HasSubstr("kkt_tolerance: expected a number > 0, got 0"));
}

TEST(SolveKkt, StochasticBackEndsAreNotChecked) {
  const Simple p;
  const SolveResult r = solve(p, specOf("ga", {{"generations", 20L}}));
  EXPECT_NE(r.status, SolveStatus::Stalled) << r.message;
  EXPECT_FALSE(r.kkt_residual);
}

TEST(SolveKkt, TheCheckCostsTwoEvaluationsWithExactGradients) {
  Valley p;
  SolverSpec spec = specOf("nlopt:LD_SLSQP");
  const SolveResult r = solve(p, spec);
  EXPECT_EQ(r.evaluations, solveWithNlopt(p, spec).evaluations + 2);
  EXPECT_EQ(r.history.back().evaluations, r.evaluations);
  EXPECT_THAT(r.message, HasSubstr("[check: 2 evaluations]"));    // x and the start
}

}  // namespace
}  // namespace flexplan
