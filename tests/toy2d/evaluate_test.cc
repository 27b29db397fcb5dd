// toy2d::Evaluate and LearnedControl: the learned controller on the game, seen through
// core's Optimizer only (a test-local optimiser here, no solver library).
#include "toy2d/evaluate.h"

#include <gtest/gtest.h>

#include <atomic>

#include "core/layout.h"
#include "core/no_optimizer.h"
#include "core/normalizer.h"

namespace assistopt::toy2d {
namespace {

// One projected gradient step of fixed length per call: enough to move u, and countable.
class StepOptimizer final : public core::Optimizer {
 public:
  explicit StepOptimizer(std::atomic<int>* made) { ++*made; }
  std::string Name() const override { return "test:step"; }
  core::Summary Minimize(const core::DifferentiableFunction& f, const core::Box& box,
                         const core::Budget&, Eigen::VectorXd* u) override {
    core::Summary s;
    s.solver = Name();
    *u = u->cwiseMax(box.lower).cwiseMin(box.upper);
    Eigen::VectorXd g(u->size());
    double cost = 0;
    f.Evaluate(u->data(), &cost, g.data());
    s.initial_cost = cost;
    if (g.norm() > 0) *u = (*u - 2.0 * g / g.norm()).cwiseMax(box.lower).cwiseMin(box.upper);
    f.Evaluate(u->data(), &s.final_cost, g.data());
    s.evaluations = 2;
    s.iterations = 1;
    s.termination = core::Termination::kIterationLimit;
    return s;
  }
};

core::AutoregressiveModel Model() {
  const core::Layout layout = core::Layout::Toy2d();
  return core::AutoregressiveModel(layout, core::Normalizer(layout.dim()), 8, 3);
}

EvaluationOptions Options(int episodes, int threads) {
  EvaluationOptions o;
  o.optimizer = [] { return std::make_unique<core::NoOptimizer>(); };  // No BP
  o.episodes = episodes;
  o.first_seed = 700;
  o.threads = threads;
  return o;
}

TEST(Evaluate, ResultsDoNotDependOnTheNumberOfWorkers) {
  const core::AutoregressiveModel model = Model();
  const GameConfig game;
  std::atomic<int> made{0};
  for (const bool optimize : {false, true}) {
    EvaluationOptions one = Options(5, 1), three = Options(5, 3);
    for (EvaluationOptions* o : {&one, &three}) {
      if (optimize) o->optimizer = [&made] { return std::make_unique<StepOptimizer>(&made); };
    }
    const EvaluationResult a = Evaluate({&model}, game, one), b = Evaluate({&model}, game, three);
    ASSERT_EQ(a.episodes.size(), 5u);
    for (size_t i = 0; i < a.episodes.size(); ++i) {
      EXPECT_EQ(a.episodes[i].steps, b.episodes[i].steps) << i;
      EXPECT_EQ(a.episodes[i].agent.back(), b.episodes[i].agent.back()) << i;
    }
    EXPECT_EQ(a.mean_p_pred, b.mean_p_pred);
    EXPECT_EQ(a.metrics.reach_and_avoid_rate, b.metrics.reach_and_avoid_rate);
  }
  EXPECT_EQ(made.load(), 10) << "one fresh optimiser per game";
}

TEST(Evaluate, TheOptimiserChangesTheGameAndIsRequiredWhenOptimizing) {
  const core::AutoregressiveModel model = Model();
  const GameConfig game;
  EvaluationOptions o = Options(3, 1);
  const EvaluationResult no_bp = Evaluate({&model}, game, o);
  o.optimizer = nullptr;
  EXPECT_THROW(Evaluate({&model}, game, o), std::invalid_argument);
  std::atomic<int> made{0};
  o.optimizer = [&made] { return std::make_unique<StepOptimizer>(&made); };
  const EvaluationResult bp = Evaluate({&model}, game, o);
  bool differs = false;
  for (size_t i = 0; i < bp.episodes.size(); ++i)
    differs =
        differs || (bp.episodes[i].agent.back() - no_bp.episodes[i].agent.back()).norm() > 1e-9;
  EXPECT_TRUE(differs);
  // The learned source reports its per-step extras.
  for (const char* k : {"p_pred", "control_ms", "abort", "neg_grad_p_x", "neg_grad_p_y"})
    EXPECT_TRUE(bp.episodes[0].extras.count(k)) << k;
}

TEST(Evaluate, PoolingTwoHalvesIsEvaluatingAllAtOnce) {
  const core::AutoregressiveModel model = Model();
  const GameConfig game;
  EvaluationOptions all = Options(6, 2), first = Options(3, 1), second = Options(3, 1);
  second.first_seed = all.first_seed + 3;
  const EvaluationResult whole = Evaluate({&model}, game, all);
  const EvaluationResult pooled =
      Pool({Evaluate({&model}, game, first), Evaluate({&model}, game, second)});
  ASSERT_EQ(pooled.episodes.size(), 6u);
  EXPECT_EQ(pooled.metrics.reach_rate, whole.metrics.reach_rate);
  EXPECT_EQ(pooled.metrics.avoid_rate, whole.metrics.avoid_rate);
  EXPECT_NEAR(pooled.mean_p_pred, whole.mean_p_pred,
              1e-9 + 0.05 * whole.mean_p_pred);  // step-weighted vs episode-weighted
  EXPECT_EQ(pooled.gradient.near_steps, whole.gradient.near_steps);
}

}  // namespace
}  // namespace assistopt::toy2d
