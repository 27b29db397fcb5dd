// Tests of robot/washing/recovery (issue 11): the collision model, OMPL planning and the
// place-and-return motion end to end on the simulator.
#include "robot/washing/recovery.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <regex>
#include <thread>

#include "robot/sim/scene.h"
#include "robot/sim/sim_pr2.h"

namespace assistopt::robot::washing {
namespace {

WorkspaceGeometry Map() { return WorkspaceGeometry(SinkGeometry{}, BasinDimensions{}); }

// Whether a capsule hits anything of the world.
bool Hits(const CollisionCapsule& c, const WorkspaceGeometry& w, double margin) {
  for (const auto& b : w.boxes) {
    if (CapsuleBoxCollide(c, b, margin)) return true;
  }
  for (const auto& d : w.capsules) {
    if (CapsuleCapsuleCollide(c, d, margin)) return true;
  }
  return false;
}

const CollisionBox& FindBox(const WorkspaceGeometry& w, const std::string& name) {
  for (const auto& b : w.boxes) {
    if (b.name == name) return b;
  }
  throw std::runtime_error("no box " + name);
}

// "pos" and "size" of a named geom in the generated MJCF.
void SceneGeom(const std::string& xml, const std::string& name, Eigen::Vector3d* pos,
               Eigen::Vector3d* size) {
  const std::regex re("name=\"" + name + "\" type=\"box\" pos=\"([^\"]+)\" size=\"([^\"]+)\"");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(xml, m, re)) << name;
  ASSERT_EQ(std::sscanf(m[1].str().c_str(), "%lf %lf %lf", &pos->x(), &pos->y(), &pos->z()), 3);
  ASSERT_EQ(std::sscanf(m[2].str().c_str(), "%lf %lf %lf", &size->x(), &size->y(), &size->z()), 3);
}

TEST(Recovery, TheMapMatchesTheSimulatedSink) {
  const sim::SinkLayout layout;
  const BasinDimensions basin;
  EXPECT_TRUE(basin.center.isApprox(layout.basin_center));
  EXPECT_TRUE(basin.half.isApprox(layout.basin_half));
  EXPECT_DOUBLE_EQ(basin.rim_z, layout.rim_z);
  EXPECT_DOUBLE_EQ(basin.floor_z, layout.floor_z);
  EXPECT_TRUE(SinkGeometry{}.spout.isApprox(layout.spout));
  EXPECT_TRUE(SinkGeometry{}.handle.isApprox(layout.handle));
  const Pr2Model model({.torso_lift = 0.2});
  const std::string xml = sim::BuildSceneXml(model, {});
  const WorkspaceGeometry map = Map();
  for (const char* name :
       {"basin_floor", "basin_front", "basin_back", "basin_right", "basin_left"}) {
    Eigen::Vector3d pos, size;
    SceneGeom(xml, name, &pos, &size);
    const CollisionBox& b = FindBox(map, name);
    EXPECT_LT((b.pose.translation() - pos).norm(), 1e-6) << name;
    EXPECT_LT((b.half - size).norm(), 1e-6) << name;
  }
}

TEST(Recovery, ACapsuleInsideTheBasinWallCollidesAndOneClearOfItDoesNot) {
  const WorkspaceGeometry map = Map();
  // Front wall: x in [0.40, 0.42], z in [0.52, 0.74].
  EXPECT_TRUE(Hits({"in_wall", {0.41, -0.10, 0.63}, {0.41, 0.0, 0.63}, 0.005}, map, 0.0));
  // Across the wall (from inside the basin to the robot's side).
  EXPECT_TRUE(Hits({"through", {0.30, -0.06, 0.65}, {0.55, -0.06, 0.65}, 0.01}, map, 0.0));
  // In the middle of the basin, 10 cm over the floor: clear.
  const CollisionCapsule mid{"mid", {0.55, -0.06, 0.62}, {0.70, -0.06, 0.62}, 0.03};
  EXPECT_FALSE(Hits(mid, map, 0.015));
  // 2 cm from the inner face of the front wall: clear at 1 cm margin, hit at 3 cm.
  const CollisionCapsule near{
      "near", {0.42 + 0.02 + 0.01, -0.1, 0.63}, {0.42 + 0.02 + 0.01, 0.0, 0.63}, 0.01};
  EXPECT_FALSE(Hits(near, map, 0.01));
  EXPECT_TRUE(Hits(near, map, 0.03));
  // The faucet spout.
  EXPECT_TRUE(Hits({"spout", {0.70, -0.08, 1.09}, {0.70, -0.08, 1.2}, 0.01}, map, 0.0));
}

TEST(Recovery, DistancesMatchHandComputedValues) {
  CollisionBox box{"b", Eigen::Isometry3d::Identity(), {0.1, 0.2, 0.3}};
  EXPECT_NEAR(SegmentBoxDistance({0.3, -1, 0}, {0.3, 1, 0}, box), 0.2, 1e-6);
  EXPECT_NEAR(SegmentBoxDistance({0.2, 0.3, 0}, {0.5, 0.6, 0}, box), std::hypot(0.1, 0.1), 1e-6);
  EXPECT_NEAR(SegmentBoxDistance({-1, 0, 0}, {1, 0, 0}, box), 0.0, 1e-9);
  box.pose = Eigen::Translation3d(1, 0, 0) * Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ());
  // Rotated: half extent along world x is now 0.2.
  EXPECT_NEAR(SegmentBoxDistance({1.5, -1, 0}, {1.5, 1, 0}, box), 0.3, 1e-6);
  EXPECT_NEAR(SegmentSegmentDistance({0, 0, 0}, {1, 0, 0}, {0.5, 0.3, -1}, {0.5, 0.3, 1}), 0.3,
              1e-12);
  EXPECT_NEAR(SegmentSegmentDistance({0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}), 1.0, 1e-12);
  EXPECT_NEAR(SegmentSegmentDistance({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}), 1.0, 1e-12);
  CollisionBox a{"a", Eigen::Isometry3d::Identity(), {0.1, 0.1, 0.1}};
  CollisionBox b{"b", Eigen::Isometry3d::Identity(), {0.1, 0.1, 0.1}};
  b.pose = Eigen::Translation3d(0.25, 0, 0) * Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ());
  // b's corner reaches 0.25 - 0.1 sqrt(2) = 0.109 < 0.1 + margin only with a margin.
  EXPECT_FALSE(BoxBoxCollide(a, b, 0.0));
  EXPECT_TRUE(BoxBoxCollide(a, b, 0.02));
  b.pose = Eigen::Translation3d(0.15, 0.15, 0) * Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX());
  EXPECT_TRUE(BoxBoxCollide(a, b, 0.0));
}

TEST(Recovery, TheOtherArmCounts) {
  const Pr2Model model({.torso_lift = 0.2});
  const ArmVector left = sim::SimPr2::DefaultStart(model, Arm::kLeft);
  WorkspaceGeometry world = Map();
  const auto forearm = ArmCapsules(model, Arm::kLeft, left)[1];
  const Eigen::Vector3d m = (forearm.a + forearm.b) / 2;
  const CollisionCapsule probe{"probe", m - Eigen::Vector3d(0.1, 0, 0),
                               m + Eigen::Vector3d(0.1, 0, 0), 0.02};
  EXPECT_FALSE(Hits(probe, world, 0.01));
  world.AddArm(model, Arm::kLeft, left, "left");
  EXPECT_TRUE(Hits(probe, world, 0.01));
  // And the moving arm at the default start is clear of both the sink and the left arm.
  const ArmVector right = sim::SimPr2::DefaultStart(model, Arm::kRight);
  EXPECT_EQ(FindCollision(model, {}, right, world, 0.015), "");
}

// Start and goal around a box put where the straight joint-space line passes.
struct Detour {
  Pr2Model model{{.torso_lift = 0.2}};
  ArmVector start, goal;
  WorkspaceGeometry world = Map();
  Detour() {
    start = sim::SimPr2::DefaultStart(model, Arm::kRight);
    // Swing the shoulder pan by 0.8 rad; a 6 cm cube where the tool is half way.
    goal = start;
    goal[0] += 0.8;
    ArmVector mid = start;
    mid[0] += 0.4;
    world.boxes.push_back({"obstacle",
                           Eigen::Isometry3d(Eigen::Translation3d(
                               model.ForwardKinematics(Arm::kRight, mid).translation())),
                           {0.03, 0.03, 0.03}});
  }
};

TEST(Recovery, PlanningAroundAnObstacleSucceedsAndEveryDenseStateIsValid) {
  Detour d;
  const MovingArm moving;
  ASSERT_EQ(FindCollision(d.model, moving, d.start, d.world, 0.015), "");
  ASSERT_EQ(FindCollision(d.model, moving, d.goal, d.world, 0.015), "");
  // The straight line is blocked.
  ASSERT_GE(DenseCheck(d.model, moving, {d.start, d.goal}, d.world, 0.015, 0.01), 0);
  const PlanResult plan = PlanJointPath(d.model, moving, d.start, d.goal, d.world, {});
  ASSERT_TRUE(plan.ok) << plan.message;
  EXPECT_GE(plan.waypoints.size(), 3u);
  EXPECT_TRUE(plan.waypoints.front().isApprox(d.start));
  EXPECT_TRUE(plan.waypoints.back().isApprox(d.goal));
  // Independent dense check: every 0.005 rad, every state collision-free and in limits.
  int states = 0;
  for (size_t i = 1; i < plan.waypoints.size(); ++i) {
    const ArmVector a = plan.waypoints[i - 1], b = plan.waypoints[i];
    const int n = static_cast<int>(std::ceil((b - a).cwiseAbs().maxCoeff() / 0.005)) + 1;
    for (int k = 0; k <= n; ++k, ++states) {
      const ArmVector q = a + (b - a) * (double(k) / n);
      ASSERT_TRUE(d.model.WithinLimits(Arm::kRight, q, 1e-9));
      ASSERT_EQ(FindCollision(d.model, moving, q, d.world, 0.015), "") << "segment " << i;
    }
  }
  std::printf("[ detour ] %zu waypoints, %.3f rad, %.4f s, %d states checked\n",
              plan.waypoints.size(), plan.length, plan.seconds, states);
  const PlanResult prm = PlanJointPath(d.model, moving, d.start, d.goal, d.world,
                                       {.planner = PlannerKind::kPrmStar, .max_seconds = 0.5});
  ASSERT_TRUE(prm.ok) << prm.message;
  EXPECT_EQ(DenseCheck(d.model, moving, prm.waypoints, d.world, 0.015, 0.005), -1);
  std::printf("[ detour PRM* ] %zu waypoints, %.3f rad, %.4f s\n", prm.waypoints.size(), prm.length,
              prm.seconds);
}

TEST(Recovery, AGoalInsideAWallFailsCleanlyWithAMessage) {
  const Pr2Model model({.torso_lift = 0.2});
  const ArmVector start = sim::SimPr2::DefaultStart(model, Arm::kRight);
  Eigen::Isometry3d target = model.ForwardKinematics(Arm::kRight, start);
  target.translation() << 0.41, -0.15, 0.65;  // inside the front wall
  const IkResult ik = SolveIk(model, Arm::kRight, target, start);
  ASSERT_TRUE(ik.ok()) << ik.message;
  const PlanResult plan = PlanJointPath(model, {}, start, ik.q, Map(), {});
  EXPECT_FALSE(plan.ok);
  EXPECT_TRUE(plan.waypoints.empty());
  EXPECT_NE(plan.message.find("goal in collision"), std::string::npos) << plan.message;
  // The tool point itself is inside the wall.
  const auto& wall = FindBox(Map(), "basin_front");
  EXPECT_LT(SegmentBoxDistance(target.translation(), target.translation(), wall), 1e-12);
}

TEST(Recovery, AMeasuredStartJustPastALimitIsPlannedFromTheLimitAndOneFarPastIsRefused) {
  const Pr2Model model({.torso_lift = 0.2});
  const JointLimits& lim = model.limits(Arm::kRight);
  ArmVector start = sim::SimPr2::DefaultStart(model, Arm::kRight);
  ArmVector goal = start;
  goal[0] += 0.2;
  constexpr int kWristFlex = 5;
  ASSERT_TRUE(std::isfinite(lim.lower[kWristFlex]));
  for (double past : {1.1e-4, 0.05}) {
    SCOPED_TRACE(past);
    start[kWristFlex] = lim.lower[kWristFlex] - past;
    const PlanResult raw = PlanJointPath(model, {}, start, goal, Map(), {});
    EXPECT_FALSE(raw.ok);
    EXPECT_NE(raw.message.find("start is outside the joint limits"), std::string::npos);
    const ArmVector from = PlanningStart(model, Arm::kRight, start);
    const PlanResult plan = PlanJointPath(model, {}, from, goal, Map(), {});
    if (past <= kMeasuredLimitOvershoot) {
      EXPECT_EQ(from[kWristFlex], lim.lower[kWristFlex]);
      for (int j = 0; j < 7; ++j)
        if (j != kWristFlex) EXPECT_EQ(from[j], start[j]) << j;
      EXPECT_TRUE(plan.ok) << plan.message;
    } else {
      EXPECT_EQ(from, start);
      EXPECT_FALSE(plan.ok);
    }
  }
}

TEST(Recovery, TheSameSeedGivesTheSamePlan) {
  Detour d;
  PlanOptions o;
  o.seed = 7;
  const PlanResult a = PlanJointPath(d.model, {}, d.start, d.goal, d.world, o);
  const PlanResult b = PlanJointPath(d.model, {}, d.start, d.goal, d.world, o);
  ASSERT_TRUE(a.ok && b.ok) << a.message << " / " << b.message;
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (size_t i = 0; i < a.waypoints.size(); ++i) EXPECT_EQ(a.waypoints[i], b.waypoints[i]);
  EXPECT_EQ(a.length, b.length);
  // Another seed explores differently (informational: simplification may still converge).
  o.seed = 8;
  const PlanResult c = PlanJointPath(d.model, {}, d.start, d.goal, d.world, o);
  ASSERT_TRUE(c.ok) << c.message;
  std::printf("[ seeds ] seed 7: %zu waypoints %.6f rad; seed 8: %zu waypoints %.6f rad\n",
              a.waypoints.size(), a.length, c.waypoints.size(), c.length);
}

// RRTConnect's budget is a count of iterations, so a plan does not depend on how busy the
// machine is: the same plan while both cores spin, and a budget too small for the detour ends
// with "no path within N iterations" (not a time).
TEST(Recovery, APlansBudgetIsIterationsSoLoadDoesNotChangeIt) {
  Detour d;
  PlanOptions o;
  o.seed = 7;
  const PlanResult quiet = PlanJointPath(d.model, {}, d.start, d.goal, d.world, o);
  ASSERT_TRUE(quiet.ok) << quiet.message;
  std::atomic<bool> stop{false};
  std::vector<std::thread> spinners;
  for (int i = 0; i < 2; ++i)
    spinners.emplace_back([&] {
      volatile double x = 0;
      while (!stop.load()) x = x + 1.0;
    });
  const PlanResult busy = PlanJointPath(d.model, {}, d.start, d.goal, d.world, o);
  stop = true;
  for (std::thread& t : spinners) t.join();
  ASSERT_TRUE(busy.ok) << busy.message;
  ASSERT_EQ(busy.waypoints.size(), quiet.waypoints.size());
  for (size_t i = 0; i < busy.waypoints.size(); ++i)
    EXPECT_EQ(busy.waypoints[i], quiet.waypoints[i]);
  o.max_iterations = 1;
  const PlanResult short_budget = PlanJointPath(d.model, {}, d.start, d.goal, d.world, o);
  EXPECT_FALSE(short_budget.ok);
  EXPECT_NE(short_budget.message.find("no path within 1 iterations"), std::string::npos)
      << short_budget.message;
  o.max_iterations = -1;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("max_iterations = -1"), std::string::npos) << error;
}

TEST(Recovery, BadOptionsThrowNamingTheValue) {
  Detour d;
  PlanOptions o;
  o.clearance = -0.1;
  try {
    PlanJointPath(d.model, {}, d.start, d.goal, d.world, o);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("clearance = -0.1"), std::string::npos) << e.what();
  }
  RecoveryOptions r;
  r.place_height = 0.5;
  std::string error;
  EXPECT_FALSE(r.IsValid(&error));
  EXPECT_NE(error.find("place_height = 0.5"), std::string::npos) << error;
  EXPECT_THROW(WorkspaceGeometry(SinkGeometry{}, BasinDimensions{.rim_z = 0.1}),
               std::invalid_argument);
}

// Forwards to the simulator and, every physics step, checks the real arm against the map
// (margin 0: an actual overlap): the tool point always, the arm capsules, the held dish
// (its simulated pose) and the other arm at every published state (100 Hz).
class CheckingDriver final : public Pr2Driver {
 public:
  CheckingDriver(sim::SimPr2& sim, const WorkspaceGeometry& world)
      : Pr2Driver(sim.model(), sim.driver_options()), sim_(sim), world_(world) {}

  double Now() const override { return sim_.Now(); }
  void Wait(double seconds) override {
    const long n = std::lround(seconds / 0.002);
    for (long i = 0; i < n; ++i) {
      sim_.Step();
      Check(i % 5 == 0);
    }
  }

  Eigen::Isometry3d release_pose = Eigen::Isometry3d::Identity();
  double slip_at_release = -1;
  std::vector<std::string> collisions;
  int checks = 0;
  double min_tool_z = 10;

 protected:
  JointState LatestJointState() override {
    JointState s;
    sim_.ReadJointState(&s);
    return s;
  }
  bool SendArmCommand(Arm arm, const ArmVector& target, double duration,
                      std::string* error) override {
    const CommandReport r = sim_.CommandArm(arm, target, duration);
    if (!r.accepted) *error = r.error;
    return r.accepted;
  }
  bool ReadObjectBox(ObjectBox* box, std::string* error) override {
    return sim_.GetObjectBox(box, error);
  }
  bool ReadCameraImage(RgbImage* image, std::string* error) override {
    return sim_.GetCameraImage(image, error);
  }
  bool WriteFaucet(bool on, std::string* error) override { return sim_.SetFaucet(on, error); }
  bool WriteGripper(Arm arm, bool open, std::string* error) override {
    if (arm == Arm::kRight && open && sim_.holding()) {
      release_pose = sim_.DishPose();
      slip_at_release = sim_.Metrics().dish_displacement;
    }
    return sim_.SetGripper(arm, open, error);
  }

 private:
  void Check(bool full) {
    ++checks;
    const Eigen::Vector3d tool = sim_.ToolPose(Arm::kRight).translation();
    min_tool_z = std::min(min_tool_z, tool.z());
    if (Hits({"tool", tool, tool, 0.0}, world_, 0.0)) collisions.push_back("tool point");
    if (!full) return;
    JointState s;
    ASSERT_TRUE(sim_.ReadJointState(&s));
    WorkspaceGeometry w = world_;
    w.AddArm(sim_.model(), Arm::kLeft, s.arm_position(Arm::kLeft), "left");
    const std::string hit = FindCollision(sim_.model(), {}, s.arm_position(Arm::kRight), w, 0.0);
    if (!hit.empty()) collisions.push_back(hit);
    if (sim_.holding()) {
      const CollisionBox dish{
          "dish", sim_.DishPose(),
          Eigen::Vector3d(sim_.dish().depth, sim_.dish().width, sim_.dish().height) / 2};
      for (const auto& b : w.boxes) {
        if (BoxBoxCollide(dish, b, 0.0)) collisions.push_back("held dish - " + b.name);
      }
    }
  }
  sim::SimPr2& sim_;
  const WorkspaceGeometry& world_;
};

// Aborts from `start` (the dish in hand), places it and returns to the default start.
void RunEndToEnd(const char* label, bool from_rinse) {
  const Pr2Model model({.torso_lift = 0.2});
  sim::SimOptions so;
  so.person.enabled = false;
  sim::SimPr2 sim(model, so);
  const ArmVector initial = sim::SimPr2::DefaultStart(model, Arm::kRight);
  ArmVector start = initial;
  if (from_rinse) {
    // The rinse pose: the dish centre 17 cm under the spout (RinseOptions::below_spout).
    const Eigen::Isometry3d tool_to_dish = sim.ToolPose(Arm::kRight).inverse() * sim.DishPose();
    Eigen::Isometry3d dish = sim.DishPose();
    dish.translation() = SinkGeometry{}.spout - Eigen::Vector3d(0, 0, 0.17);
    const IkResult ik = SolveIk(model, Arm::kRight, dish * tool_to_dish.inverse(), initial);
    ASSERT_TRUE(ik.ok()) << ik.message;
    start = ik.q;
  }
  sim.Reset(start, sim::SimPr2::DefaultStart(model, Arm::kLeft));
  ASSERT_TRUE(sim.holding());
  const WorkspaceGeometry map = Map();
  CheckingDriver driver(sim, map);
  const RecoveryReport r = PlaceDishAndReturn(driver, {}, map, initial);
  ASSERT_TRUE(r.ok) << r.message;
  EXPECT_TRUE(r.collision_free_plan);
  EXPECT_FALSE(sim.holding());
  // Released low: the dish bottom within 6 cm of the floor, level, not yet slipped.
  const double half_h = sim.dish().height / 2;
  const Eigen::Vector3d half(sim.dish().depth / 2, sim.dish().width / 2, half_h);
  const double release = r.release_height;  // the recognised box's lowest corner
  const double release_true = driver.release_pose.translation().z() -
                              driver.release_pose.linear().row(2).cwiseAbs().dot(half) -
                              map.basin.floor_z;
  EXPECT_GT(release_true, 0.0);
  EXPECT_LT(release_true, 0.06);
  EXPECT_NEAR(release, release_true, 0.01);
  // Level, or tilted by the search's fallback (at most max_tilt).
  EXPECT_GT(driver.release_pose.linear()(2, 2), std::cos(RecoveryOptions{}.max_tilt + 0.05));
  EXPECT_LT(driver.slip_at_release, 0.01);
  // It lies in the basin now, on the floor.
  const Eigen::Vector3d dish = sim.DishPose().translation();
  EXPECT_TRUE(map.InsideBasin(dish)) << dish.transpose();
  EXPECT_LT(dish.z() - half_h - map.basin.floor_z, 0.01) << dish.transpose();
  // Back at the initial pose.
  JointState s;
  ASSERT_TRUE(sim.ReadJointState(&s));
  const ArmVector q = s.arm_position(Arm::kRight);
  EXPECT_LT((model.UnwrapNear(Arm::kRight, q, initial) - initial).cwiseAbs().maxCoeff(), 0.03);
  EXPECT_LT(r.final_error, 0.03);
  // No arm-world collision during execution.
  EXPECT_TRUE(driver.collisions.empty())
      << driver.collisions.size() << " collisions, first: " << driver.collisions.front();
  EXPECT_GT(driver.checks, 1000);
  EXPECT_EQ(r.clamped_commands, 0);  // the timing respects the velocity limits
  std::printf(
      "[ recovery %s ] %s: tilt %.2f rad, %d waypoints, %.3f rad, plan %.3f s, %d commands, %.1f s "
      "driver time, "
      "release %.3f m (true %.3f), slip %.4f m, search %.2f s, final error %.4f rad, lowest tool z "
      "%.3f, %d checks\n",
      label, r.message.c_str(), r.place_tilt, r.waypoints, r.path_length, r.plan_seconds,
      r.commands, r.seconds, release, release_true, driver.slip_at_release, r.search_seconds,
      r.final_error, driver.min_tool_z, driver.checks);
}

TEST(Recovery, EndToEndTheDishEndsInTheBasinAndTheArmReturnsWithoutCollisions) {
  RunEndToEnd("default start", false);
}

TEST(Recovery, EndToEndFromTheRinsePoseUnderTheSpout) { RunEndToEnd("rinse pose", true); }

}  // namespace
}  // namespace assistopt::robot::washing
