#include "solvers/registry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "solvers/testing/problems.h"

namespace assistopt::solvers {
namespace {

std::string ErrorOf(const std::string& name, const std::map<std::string, std::string>& options) {
  try {
    MakeOptimizer(name, options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Registry, ListsTheIssuesSolvers) {
  const auto names = RegisteredSolverNames();
  for (const char* expected : {"nsgd", "nlopt:lbfgs", "nlopt:mma", "nlopt:slsqp", "nlopt:bobyqa",
                               "ipopt", "ceres:lbfgs", "cem"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  EXPECT_EQ(RegisteredSolvers().size(), names.size());
}

TEST(Registry, BuildsEverySolverWithDefaultOptions) {
  for (const auto& info : RegisteredSolvers()) {
    auto solver = MakeOptimizer(info.name);
    ASSERT_NE(solver, nullptr);
    EXPECT_EQ(solver->Name(), info.name);
    EXPECT_FALSE(info.description.empty());
    EXPECT_FALSE(info.bounds.empty());
  }
}

TEST(Registry, DocumentedDefaultsParseBack) {
  for (const auto& info : RegisteredSolvers()) {
    std::map<std::string, std::string> options;
    for (const auto& doc : info.options) {
      EXPECT_FALSE(doc.meaning.empty()) << info.name << " " << doc.key;
      options[doc.key] = doc.default_value;
    }
    EXPECT_NO_THROW(MakeOptimizer(info.name, options)) << info.name;
  }
}

TEST(Registry, UnknownSolverNamesTheValidOnes) {
  const std::string error = ErrorOf("nlopt:lbgfs", {});
  EXPECT_NE(error.find("unknown solver 'nlopt:lbgfs'"), std::string::npos) << error;
  EXPECT_NE(error.find("nlopt:lbfgs"), std::string::npos) << error;
  EXPECT_NE(error.find("cem"), std::string::npos) << error;
}

TEST(Registry, UnknownOptionKeyIsAnErrorNotIgnored) {
  const std::string error = ErrorOf("nsgd", {{"epsilom", "0.1"}});
  EXPECT_NE(error.find("unknown option 'epsilom'"), std::string::npos) << error;
  EXPECT_NE(error.find("epsilon"), std::string::npos) << error;
}

TEST(Registry, BadValuesAreRejected) {
  EXPECT_NE(ErrorOf("nsgd", {{"epsilon", "0.1x"}}).find("bad value '0.1x'"), std::string::npos);
  EXPECT_NE(ErrorOf("nsgd", {{"epsilon", "nan"}}).find("bad value"), std::string::npos);
  EXPECT_NE(ErrorOf("cem", {{"population", "3.5"}}).find("bad value"), std::string::npos);
  EXPECT_NE(ErrorOf("cem", {{"seed", "-1"}}).find("bad value"), std::string::npos);
  EXPECT_NE(ErrorOf("ipopt", {{"warm_start", "maybe"}}).find("bad value"), std::string::npos);
  EXPECT_NE(ErrorOf("nsgd", {{"epsilon", ""}}).find("bad value"), std::string::npos);
}

TEST(Registry, ValuesFailingIsValidAreRejected) {
  EXPECT_NE(ErrorOf("nsgd", {{"epsilon", "-0.1"}}).find("epsilon must lie"), std::string::npos);
  EXPECT_NE(ErrorOf("nsgd", {{"epsilon", "1e308"}}).find("epsilon must lie"), std::string::npos);
  EXPECT_NE(ErrorOf("cem", {{"elites", "100"}}).find("elites must be"), std::string::npos);
  EXPECT_NE(ErrorOf("ipopt", {{"mu_strategy", "fast"}}).find("mu_strategy"), std::string::npos);
  EXPECT_NE(ErrorOf("ceres:lbfgs", {{"boundary_margin", "1"}}).find("boundary_margin"),
            std::string::npos);
  EXPECT_NE(ErrorOf("nlopt:slsqp", {{"xtol_rel", "-1"}}).find("must be >= 0"), std::string::npos);
}

TEST(Registry, StringOptionsReachTheSolver) {
  // One nsgd step of 0.25 from 0 on f = (u - 1)^2 lands at 0.25; the default (0.01) would not.
  const testing::Quadratic f(Eigen::VectorXd::Ones(1), Eigen::VectorXd::Ones(1));
  Eigen::VectorXd u = Eigen::VectorXd::Zero(1);
  auto solver = MakeOptimizer("nsgd", {{"epsilon", "0.25"}, {"iterations", "+1"}});
  solver->Minimize(f, testing::MakeBox(1, -2.0, 2.0), {.max_iterations = 10}, &u);
  EXPECT_DOUBLE_EQ(u[0], 0.25);
}

TEST(Registry, FlagsSolversThatHonourConstraints) {
  for (const auto& info : RegisteredSolvers()) {
    const bool expected = info.name == "ipopt" || info.name == "nlopt:mma" ||
                          info.name == "nlopt:slsqp" || info.name == "nlopt:cobyla";
    EXPECT_EQ(info.honours_constraints, expected) << info.name;
  }
}

}  // namespace
}  // namespace assistopt::solvers
