// Builds a model, saves and reloads it, and takes one control step.
#include <cstdio>

#include "core/controller.h"
#include "core/model.h"
#ifdef HAVE_SOLVERS
#include "solvers/registry.h"
#endif

int main() {
  using namespace assistopt::core;
  const Layout layout = Layout::Toy2d();
  AutoregressiveModel model(layout, Normalizer(layout.dim()), 8, 1);
  SaveModel(model, "consumer.model");
  const AutoregressiveModel loaded = LoadModel("consumer.model", layout);
  ControllerOptions options;
#ifdef HAVE_SOLVERS
  auto solver = assistopt::solvers::MakeOptimizer("nsgd");
#else
  options.optimize = false;
  Optimizer* solver_ptr = nullptr;
#endif
  Box box{Eigen::VectorXd::Constant(2, -1.0), Eigen::VectorXd::Constant(2, 1.0)};
#ifdef HAVE_SOLVERS
  Controller controller(loaded, box, options, solver.get());
#else
  Controller controller(loaded, box, options, solver_ptr);
#endif
  const ControlDecision d = controller.Step(Eigen::VectorXd::Zero(4), ControlReferences::None(layout));
  const bool ok = box.Contains(d.u) && d.p_pred >= 0.0 && d.p_pred <= 1.0;
  std::printf("consumer: u = (%g, %g), p = %g: %s\n", d.u[0], d.u[1], d.p_pred, ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
