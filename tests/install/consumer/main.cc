// Builds a model, saves and reloads it, and takes one control step.
#include <cmath>
#include <cstdio>

#include "core/controller.h"
#include "core/model.h"
#include "core/no_optimizer.h"
#ifdef HAVE_SOLVERS
#include "solvers/registry.h"
#endif
#ifdef HAVE_ROBOT
#include "robot/pr2_driver.h"
#include "robot/pr2_model.h"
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
  NoOptimizer none;  // No BP
  Optimizer* solver_ptr = &none;
#endif
  Box box{Eigen::VectorXd::Constant(2, -1.0), Eigen::VectorXd::Constant(2, 1.0)};
#ifdef HAVE_SOLVERS
  Controller controller(loaded, box, options, solver.get());
#else
  Controller controller(loaded, box, options, solver_ptr);
#endif
  const ControlDecision d =
      controller.Step(Eigen::VectorXd::Zero(4), ControlReferences::None(layout));
  bool ok = box.Contains(d.u) && d.p_pred >= 0.0 && d.p_pred <= 1.0;
  std::printf("consumer: u = (%g, %g), p = %g: %s\n", d.u[0], d.u[1], d.p_pred,
              ok ? "ok" : "FAILED");
#ifdef HAVE_ROBOT
  // Fixed-size Eigen objects cross the library boundary here (Isometry3d, a struct of
  // 14-vectors): the consumer is built without the library's -march, so this checks that
  // the pinned Eigen alignment keeps the layouts equal. FK at q = 0 (robot/README.md).
  const assistopt::robot::Pr2Model pr2;  // torso_lift 0
  const Eigen::Isometry3d tool =
      pr2.ForwardKinematics(assistopt::robot::Arm::kRight, assistopt::robot::ArmVector::Zero());
  const bool fk_ok = std::abs(tool.translation().z() - 0.7907) < 1e-3 &&
                     std::abs(tool.translation().x() - 0.951) < 1e-3;
  std::printf("consumer: right tool at q = 0: (%.4f, %.4f, %.4f): %s\n", tool.translation().x(),
              tool.translation().y(), tool.translation().z(), fk_ok ? "ok" : "FAILED");
  ok = ok && fk_ok;
#endif
  return ok ? 0 : 1;
}
