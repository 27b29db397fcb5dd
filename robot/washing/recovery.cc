#include "robot/washing/recovery.h"

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "core/elapsed.h"
#include "core/message.h"

namespace assistopt::robot::washing {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

bool Fail(std::string* error, const std::string& message) {
  if (error) *error = message;
  return false;
}

CollisionBox AxisBox(const std::string& name, const Eigen::Vector3d& lo,
                     const Eigen::Vector3d& hi) {
  CollisionBox b;
  b.name = name;
  b.pose.translation() = (lo + hi) / 2;
  b.half = (hi - lo) / 2;
  return b;
}

CollisionBox CentredBox(const std::string& name, const Eigen::Vector3d& c,
                        const Eigen::Vector3d& half) {
  return AxisBox(name, c - half, c + half);
}

// Distance of a point (box frame) to an axis-aligned box centred at the origin.
double PointBoxDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& half) {
  return (p.cwiseAbs() - half).cwiseMax(0.0).norm();
}

// RAII: OMPL's console quiet while planning (restores the previous level).
struct QuietOmpl {
  QuietOmpl() : previous(ompl::msg::getLogLevel()) { ompl::msg::setLogLevel(ompl::msg::LOG_NONE); }
  ~QuietOmpl() { ompl::msg::setLogLevel(previous); }
  ompl::msg::LogLevel previous;
};

double MaxAbs(const ArmVector& v) { return v.cwiseAbs().maxCoeff(); }

// z of a box's lowest corner.
double LowestPoint(const Eigen::Isometry3d& pose, const Eigen::Vector3d& half) {
  return pose.translation().z() - pose.linear().row(2).cwiseAbs().dot(half);
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Geometry.

bool BasinDimensions::IsValid(std::string* error) const {
  if (!center.allFinite()) return Fail(error, "basin center must be finite");
  if (!(half.x() > 0 && half.y() > 0)) {
    return Fail(error, "basin half = (" + core::NumberText(half.x()) + ", " +
                           core::NumberText(half.y()) + ") must be > 0");
  }
  if (!(rim_z > floor_z)) {
    return Fail(error, "rim_z = " + core::NumberText(rim_z) +
                           " must be above floor_z = " + core::NumberText(floor_z));
  }
  if (!(wall > 0)) return Fail(error, "wall = " + core::NumberText(wall) + " must be > 0");
  if (!(counter_width >= 0 && counter_front >= 0 && counter_thickness > 0)) {
    return Fail(error, "counter_width/front must be >= 0 and counter_thickness > 0");
  }
  if (!(post_radius > 0 && spout_radius > 0)) return Fail(error, "faucet radii must be > 0");
  return true;
}

WorkspaceGeometry::WorkspaceGeometry(const SinkGeometry& sink, const BasinDimensions& b)
    : basin(b) {
  std::string error;
  if (!b.IsValid(&error)) throw std::invalid_argument("BasinDimensions: " + error);
  const double w = b.wall, h = (b.rim_z - b.floor_z) / 2, zc = (b.rim_z + b.floor_z) / 2;
  const Eigen::Vector2d c = b.center, hh = b.half;
  // Floor and walls exactly as scene.cc builds them.
  boxes.push_back(CentredBox("basin_floor", {c.x(), c.y(), b.floor_z - w},
                             {hh.x() + 2 * w, hh.y() + 2 * w, w}));
  boxes.push_back(
      CentredBox("basin_front", {c.x() - hh.x() - w, c.y(), zc}, {w, hh.y() + 2 * w, h}));
  boxes.push_back(
      CentredBox("basin_back", {c.x() + hh.x() + w, c.y(), zc}, {w, hh.y() + 2 * w, h}));
  boxes.push_back(CentredBox("basin_right", {c.x(), c.y() - hh.y() - w, zc}, {hh.x(), w, h}));
  boxes.push_back(CentredBox("basin_left", {c.x(), c.y() + hh.y() + w, zc}, {hh.x(), w, h}));
  // Counter slabs (the map's addition), top at the rim, around the walls' outer faces.
  const double x0 = c.x() - hh.x() - 2 * w, x1 = c.x() + hh.x() + 2 * w;
  const double y0 = c.y() - hh.y() - 2 * w, y1 = c.y() + hh.y() + 2 * w;
  const double zt = b.rim_z, zb = b.rim_z - b.counter_thickness, cw = b.counter_width;
  boxes.push_back(AxisBox("counter_back", {x1, y0 - cw, zb}, {x1 + cw, y1 + cw, zt}));
  boxes.push_back(AxisBox("counter_front", {x0 - b.counter_front, y0 - cw, zb}, {x0, y1 + cw, zt}));
  boxes.push_back(AxisBox("counter_right", {x0, y0 - cw, zb}, {x1, y0, zt}));
  boxes.push_back(AxisBox("counter_left", {x0, y1, zb}, {x1, y1 + cw, zt}));
  // Faucet: post from the rim, spout arm to above the water exit, handle (scene.cc).
  const Eigen::Vector3d post(c.x() + hh.x() + b.post_offset, sink.spout.y(), b.rim_z);
  const Eigen::Vector3d top(post.x(), post.y(), sink.spout.z() + 0.03);
  capsules.push_back({"faucet_post", post, top, b.post_radius});
  capsules.push_back(
      {"faucet_spout", top, sink.spout + Eigen::Vector3d(0, 0, 0.015), b.spout_radius});
  capsules.push_back({"faucet_handle", top, sink.handle, 0.008});
}

void WorkspaceGeometry::AddArm(const Pr2Model& model, Arm arm, const ArmVector& q,
                               const std::string& prefix) {
  for (auto& c : ArmCapsules(model, arm, q, {}, prefix)) capsules.push_back(std::move(c));
}

bool WorkspaceGeometry::InsideBasin(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d d = (p.head<2>() - basin.center).cwiseAbs();
  return d.x() <= basin.half.x() && d.y() <= basin.half.y() && p.z() >= basin.floor_z &&
         p.z() <= basin.rim_z;
}

bool ArmShape::IsValid(std::string* error) const {
  if (!(upper_arm_radius > 0 && forearm_radius > 0 && gripper_radius > 0)) {
    return Fail(error, "arm capsule radii must be > 0");
  }
  return true;
}

std::vector<CollisionCapsule> ArmCapsules(const Pr2Model& model, Arm arm, const ArmVector& q,
                                          const ArmShape& shape, const std::string& prefix) {
  const auto f = model.JointFrames(arm, q);  // joints 0..6, tool last
  // Upper arm: shoulder lift axis to the elbow; forearm: elbow to the wrist (flex = roll
  // origin); gripper: wrist to the tool point (palm and fingers).
  return {{prefix + "_upper_arm", f[1].translation(), f[3].translation(), shape.upper_arm_radius},
          {prefix + "_forearm", f[3].translation(), f[5].translation(), shape.forearm_radius},
          {prefix + "_gripper", f[5].translation(), f[7].translation(), shape.gripper_radius}};
}

double SegmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const CollisionBox& box) {
  const Eigen::Isometry3d inv = box.pose.inverse();
  const Eigen::Vector3d pa = inv * a, pb = inv * b;
  auto f = [&](double t) { return PointBoxDistance(pa + t * (pb - pa), box.half); };
  // The distance along the segment is convex in t: golden-section search.
  constexpr double kPhi = 0.6180339887498949;
  double lo = 0, hi = 1, x1 = hi - kPhi * (hi - lo), x2 = lo + kPhi * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 40 && hi - lo > 1e-7; ++i) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - kPhi * (hi - lo), f1 = f(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + kPhi * (hi - lo), f2 = f(x2);
    }
  }
  return std::min({f1, f2, f(0), f(1)});
}

double SegmentSegmentDistance(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                              const Eigen::Vector3d& q0, const Eigen::Vector3d& q1) {
  // Closest points of two segments (Ericson, Real-Time Collision Detection, 5.1.9).
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double kEps = 1e-12;
  double s = 0, t = 0;
  if (a <= kEps && e <= kEps) return r.norm();
  if (a <= kEps) {
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= kEps) {
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double bb = d1.dot(d2), denom = a * e - bb * bb;
      s = denom > kEps ? std::clamp((bb * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (bb * s + f) / e;
      if (t < 0) {
        t = 0, s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1, s = std::clamp((bb - c) / a, 0.0, 1.0);
      }
    }
  }
  return ((p0 + s * d1) - (q0 + t * d2)).norm();
}

bool CapsuleBoxCollide(const CollisionCapsule& c, const CollisionBox& box, double margin) {
  const double reach = c.radius + margin;
  // Bounding spheres first.
  const Eigen::Vector3d mid = (c.a + c.b) / 2;
  if ((mid - box.pose.translation()).norm() > box.half.norm() + (c.b - c.a).norm() / 2 + reach) {
    return false;
  }
  return SegmentBoxDistance(c.a, c.b, box) < reach;
}

bool CapsuleCapsuleCollide(const CollisionCapsule& c, const CollisionCapsule& d, double margin) {
  return SegmentSegmentDistance(c.a, c.b, d.a, d.b) < c.radius + d.radius + margin;
}

bool BoxBoxCollide(const CollisionBox& a, const CollisionBox& b, double margin) {
  // Separating axes (Gottschalk et al.), box a grown by the margin on every face.
  const Eigen::Vector3d ha = a.half.array() + margin, hb = b.half;
  const Eigen::Matrix3d r = a.pose.linear().transpose() * b.pose.linear();
  const Eigen::Matrix3d ar = r.cwiseAbs().array() + 1e-9;
  const Eigen::Vector3d t =
      a.pose.linear().transpose() * (b.pose.translation() - a.pose.translation());
  for (int i = 0; i < 3; ++i) {
    if (std::abs(t[i]) > ha[i] + ar.row(i).dot(hb)) return false;
    if (std::abs(t.dot(r.col(i))) > ar.col(i).dot(ha) + hb[i]) return false;
  }
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ha[i1] * ar(i2, j) + ha[i2] * ar(i1, j);
      const double rb = hb[j1] * ar(i, j2) + hb[j2] * ar(i, j1);
      if (std::abs(t[i2] * r(i1, j) - t[i1] * r(i2, j)) > ra + rb) return false;
    }
  }
  return true;
}

namespace {

// The collision test behind FindCollision and the planner (names only on a hit).
bool Collides(const Pr2Model& model, const MovingArm& moving, const ArmVector& q,
              const WorkspaceGeometry& world, double margin, std::string* what) {
  const auto parts = ArmCapsules(model, moving.arm, q, moving.shape, "arm");
  auto hit = [&](const std::string& a, const std::string& b) {
    if (what) *what = a + " - " + b;
    return true;
  };
  for (const auto& p : parts) {
    for (const auto& box : world.boxes) {
      if (CapsuleBoxCollide(p, box, margin)) return hit(p.name, box.name);
    }
    for (const auto& c : world.capsules) {
      if (CapsuleCapsuleCollide(p, c, margin)) return hit(p.name, c.name);
    }
  }
  if (!moving.holding) return false;
  CollisionBox dish{"dish", model.ForwardKinematics(moving.arm, q) * moving.tool_to_object,
                    moving.object_half};
  for (const auto& box : world.boxes) {
    if (BoxBoxCollide(dish, box, margin)) return hit("dish", box.name);
  }
  for (const auto& c : world.capsules) {
    if (CapsuleBoxCollide(c, dish, margin)) return hit("dish", c.name);
  }
  return false;
}

}  // namespace

std::string FindCollision(const Pr2Model& model, const MovingArm& moving, const ArmVector& q,
                          const WorkspaceGeometry& world, double margin) {
  std::string what;
  return Collides(model, moving, q, world, margin, &what) ? what : std::string();
}

int DenseCheck(const Pr2Model& model, const MovingArm& moving,
               const std::vector<ArmVector>& waypoints, const WorkspaceGeometry& world,
               double margin, double step, std::string* message) {
  int index = 0;
  for (size_t i = 0; i < waypoints.size(); ++i) {
    const ArmVector a = waypoints[i];
    const ArmVector d =
        i + 1 < waypoints.size() ? ArmVector(waypoints[i + 1] - a) : ArmVector(ArmVector::Zero());
    const int n = std::max(1, static_cast<int>(std::ceil(MaxAbs(d) / step)));
    const int last = i + 1 < waypoints.size() ? n - 1 : 0;  // the next segment starts at n
    for (int k = 0; k <= last; ++k, ++index) {
      const ArmVector q = a + d * (static_cast<double>(k) / n);
      std::string what;
      if (Collides(model, moving, q, world, margin, &what)) {
        if (message) *message = "state " + std::to_string(index) + " collides: " + what;
        return index;
      }
    }
  }
  return -1;
}

// ---------------------------------------------------------------------------------------
// Planning.

bool PlanOptions::IsValid(std::string* error) const {
  if (!(max_seconds > 0 && max_seconds <= 600)) {
    return Fail(error, "max_seconds = " + core::NumberText(max_seconds) + " is outside (0, 600]");
  }
  if (max_iterations < 0 || max_iterations > 100000000) {
    return Fail(error,
                "max_iterations = " + std::to_string(max_iterations) + " is outside [0, 1e8]");
  }
  if (!(timeout_seconds > 0 && timeout_seconds <= 3600)) {
    return Fail(error,
                "timeout_seconds = " + core::NumberText(timeout_seconds) + " is outside (0, 3600]");
  }
  if (!(clearance >= 0))
    return Fail(error, "clearance = " + core::NumberText(clearance) + " must be >= 0");
  if (!(check_step > 0 && check_step <= 0.1)) {
    return Fail(error, "check_step = " + core::NumberText(check_step) + " rad is outside (0, 0.1]");
  }
  if (!(continuous_window > 0 && continuous_window <= 2 * M_PI)) {
    return Fail(error, "continuous_window = " + core::NumberText(continuous_window) +
                           " is outside (0, 2 pi]");
  }
  if (!(range >= 0)) return Fail(error, "range = " + core::NumberText(range) + " must be >= 0");
  if (seed == 0) return Fail(error, "seed = 0 is ignored by ompl::RNG::setSeed; use >= 1");
  return true;
}

namespace {

ArmVector FromState(const ob::State* s) {
  const double* v = s->as<ob::RealVectorStateSpace::StateType>()->values;
  ArmVector q;
  for (int j = 0; j < kArmDof; ++j) q[j] = v[j];
  return q;
}

std::shared_ptr<ob::RealVectorStateSpace> ArmSpace(const Pr2Model& model, Arm arm,
                                                   const ArmVector& start, double window) {
  auto space = std::make_shared<ob::RealVectorStateSpace>(kArmDof);
  ob::RealVectorBounds bounds(kArmDof);
  const JointLimits& lim = model.limits(arm);
  for (int j = 0; j < kArmDof; ++j) {
    bounds.setLow(j, lim.continuous[j] ? start[j] - window : lim.lower[j]);
    bounds.setHigh(j, lim.continuous[j] ? start[j] + window : lim.upper[j]);
  }
  space->setBounds(bounds);
  return space;
}

// Start/goal checks before OMPL; "" when both are fine.
std::string CheckEnds(const Pr2Model& model, const MovingArm& moving, const ArmVector& start,
                      const ArmVector& goal, const WorkspaceGeometry& world, const PlanOptions& o) {
  const Arm arm = moving.arm;
  if (!model.WithinLimits(arm, start, 1e-6)) return "start is outside the joint limits";
  if (!model.WithinLimits(arm, goal, 1e-6)) return "goal is outside the joint limits";
  const JointLimits& lim = model.limits(arm);
  for (int j = 0; j < kArmDof; ++j) {
    if (lim.continuous[j] && std::abs(goal[j] - start[j]) > o.continuous_window) {
      return "goal joint " + std::to_string(j) + " is outside the continuous window";
    }
  }
  std::string what;
  if (Collides(model, moving, start, world, o.clearance, &what)) {
    return "start in collision: " + what;
  }
  if (Collides(model, moving, goal, world, o.clearance, &what)) return "goal in collision: " + what;
  return "";
}

}  // namespace

ArmVector PlanningStart(const Pr2Model& model, Arm arm, const ArmVector& measured) {
  if (!model.WithinLimits(arm, measured, kMeasuredLimitOvershoot)) return measured;
  return model.ClampPosition(arm, measured);
}

PlanResult PlanJointPath(const Pr2Model& model, const MovingArm& moving, const ArmVector& start,
                         const ArmVector& goal_in, const WorkspaceGeometry& world,
                         const PlanOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("PlanOptions: " + error);
  if (!start.allFinite() || !goal_in.allFinite()) {
    throw std::invalid_argument("PlanJointPath: start and goal must be finite");
  }
  // OMPL's seed is process-global and its planners share RNG state: plans from several
  // threads (the washing ablation runs episodes in parallel) take turns, each seeded anew,
  // so a plan depends on its own inputs only.
  static std::mutex planning;
  const std::lock_guard<std::mutex> lock(planning);
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult result;
  const ArmVector goal = model.UnwrapNear(moving.arm, goal_in, start);
  result.message = CheckEnds(model, moving, start, goal, world, o);
  if (!result.message.empty()) {
    result.seconds = core::SecondsSince(t0);
    return result;
  }
  QuietOmpl quiet;
  ompl::RNG::setSeed(o.seed);  // before any RNG of this plan exists (see the header)
  auto space = ArmSpace(model, moving.arm, start, o.continuous_window);
  og::SimpleSetup ss(space);
  ss.setStateValidityChecker([&](const ob::State* s) {
    return !Collides(model, moving, FromState(s), world, o.clearance, nullptr);
  });
  ss.getSpaceInformation()->setStateValidityCheckingResolution(o.check_step /
                                                               space->getMaximumExtent());
  if (o.planner == PlannerKind::kRrtConnect) {
    auto rrt = std::make_shared<og::RRTConnect>(ss.getSpaceInformation());
    if (o.range > 0) rrt->setRange(o.range);
    ss.setPlanner(rrt);
  } else {
    ss.setPlanner(std::make_shared<og::PRMstar>(ss.getSpaceInformation()));
  }
  ob::ScopedState<> s(space), g(space);
  for (int j = 0; j < kArmDof; ++j) s[j] = start[j], g[j] = goal[j];
  ss.setStartAndGoalStates(s, g);
  // RRTConnect evaluates its termination condition once per loop, in the same order for the
  // same seed and inputs: counting the evaluations is a budget independent of the load.
  const bool by_count = o.planner == PlannerKind::kRrtConnect && o.max_iterations > 0;
  long evaluations = 0;
  const auto t_plan = std::chrono::steady_clock::now();
  const ob::PlannerStatus status = by_count ? ss.solve(ob::PlannerTerminationCondition([&] {
    return ++evaluations > o.max_iterations || core::SecondsSince(t_plan) > o.timeout_seconds;
  }))
                                            : ss.solve(o.max_seconds);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    const std::string budget = !by_count ? core::NumberText(o.max_seconds) + " s"
                               : evaluations > o.max_iterations
                                   ? std::to_string(o.max_iterations) + " iterations"
                                   : core::NumberText(o.timeout_seconds) +
                                         " s (the safety timeout, before " +
                                         std::to_string(o.max_iterations) + " iterations)";
    result.message = "no path within " + budget + " (" + status.asString() + ")";
    result.seconds = core::SecondsSince(t0);
    return result;
  }
  og::PathGeometric path = ss.getSolutionPath();
  if (o.simplify) og::PathSimplifier(ss.getSpaceInformation()).simplifyMax(path);
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    result.waypoints.push_back(FromState(path.getState(i)));
  }
  result.waypoints.front() = start;  // exactly, for the caller's bookkeeping
  result.waypoints.back() = goal;
  for (size_t i = 1; i < result.waypoints.size(); ++i) {
    result.length += (result.waypoints[i] - result.waypoints[i - 1]).norm();
  }
  std::string what;
  if (DenseCheck(model, moving, result.waypoints, world, o.clearance, o.check_step, &what) >= 0) {
    result.message = "dense re-check failed: " + what;
    result.seconds = core::SecondsSince(t0);
    return result;
  }
  result.ok = true;
  result.message = std::to_string(result.waypoints.size()) + " waypoints, " +
                   core::NumberText(result.length) + " rad";
  result.seconds = core::SecondsSince(t0);
  return result;
}

std::vector<double> TimeParameterise(const Pr2Model& model, Arm arm,
                                     const std::vector<ArmVector>& waypoints,
                                     double speed_fraction) {
  if (!(speed_fraction > 0 && speed_fraction <= 1)) {
    throw std::invalid_argument("TimeParameterise: speed_fraction = " +
                                core::NumberText(speed_fraction) + " is outside (0, 1]");
  }
  const ArmVector vmax = model.limits(arm).velocity * speed_fraction;
  std::vector<double> times;
  double t = 0;
  for (size_t i = 0; i < waypoints.size(); ++i) {
    if (i > 0) t += (waypoints[i] - waypoints[i - 1]).cwiseAbs().cwiseQuotient(vmax).maxCoeff();
    times.push_back(t);
  }
  return times;
}

// ---------------------------------------------------------------------------------------
// Place and return.

bool RecoveryOptions::IsValid(std::string* error) const {
  if (!(place_height > 0 && place_height <= 0.1)) {
    return Fail(error,
                "place_height = " + core::NumberText(place_height) + " m is outside (0, 0.1]");
  }
  if (!(wall_margin >= 0))
    return Fail(error, "wall_margin = " + core::NumberText(wall_margin) + " < 0");
  if (!(grid_step > 0))
    return Fail(error, "grid_step = " + core::NumberText(grid_step) + " must be > 0");
  if (!(yaw_step > 0) || yaw_steps < 0) return Fail(error, "yaw_step must be > 0, yaw_steps >= 0");
  if (!(max_tilt >= 0 && max_tilt <= 0.6)) {
    return Fail(error, "max_tilt = " + core::NumberText(max_tilt) + " rad is outside [0, 0.6]");
  }
  if (!(tilt_step > 0))
    return Fail(error, "tilt_step = " + core::NumberText(tilt_step) + " must be > 0");
  if (max_ik_solves < 1 || max_ik_solves > 1000000)
    return Fail(error, "max_ik_solves = " + std::to_string(max_ik_solves) + " is outside [1, 1e6]");
  if (!(lift >= 0 && lift <= 0.3))
    return Fail(error, "lift = " + core::NumberText(lift) + " is outside [0, 0.3]");
  if (!(speed_fraction > 0 && speed_fraction <= 1)) {
    return Fail(error,
                "speed_fraction = " + core::NumberText(speed_fraction) + " is outside (0, 1]");
  }
  if (!(period > 0)) return Fail(error, "period = " + core::NumberText(period) + " must be > 0");
  if (!(settle >= 0)) return Fail(error, "settle = " + core::NumberText(settle) + " must be >= 0");
  if (!(goal_tolerance > 0)) return Fail(error, "goal_tolerance must be > 0");
  std::string sub;
  if (!plan.IsValid(&sub)) return Fail(error, "plan: " + sub);
  if (!shape.IsValid(&sub)) return Fail(error, "shape: " + sub);
  if (!ik.IsValid(&sub)) return Fail(error, "ik: " + sub);
  return true;
}

namespace {

struct PlacePose {
  bool ok = false;
  ArmVector place = ArmVector::Zero();
  ArmVector lift = ArmVector::Zero();
  double tilt = 0;
  int ik_solves = 0;
  int ik_failures = 0;
  std::map<std::string, int> collisions;  // first collision of rejected candidates
  std::string Summary() const {
    std::string out =
        std::to_string(ik_solves) + " IK solves, " + std::to_string(ik_failures) + " unreachable";
    for (const auto& [what, n] : collisions) out += ", " + what + " x" + std::to_string(n);
    return out;
  }
};

// Whether the level dish footprint (half extents, yaw) at xy lies inside the basin's inner
// walls by `margin`.
bool FootprintInside(const BasinDimensions& b, const Eigen::Vector2d& xy, double yaw,
                     const Eigen::Vector3d& half, double margin) {
  const double c = std::abs(std::cos(yaw)), s = std::abs(std::sin(yaw));
  const Eigen::Vector2d extent(c * half.x() + s * half.y(), s * half.x() + c * half.y());
  const Eigen::Vector2d d = (xy - b.center).cwiseAbs() + extent;
  return d.x() <= b.half.x() - margin && d.y() <= b.half.y() - margin;
}

// Candidate dish centres: a grid over the basin, nearest to the centre first.
std::vector<Eigen::Vector2d> PlaceGrid(const BasinDimensions& b, double step) {
  std::vector<Eigen::Vector2d> grid;
  const int nx = static_cast<int>(b.half.x() / step), ny = static_cast<int>(b.half.y() / step);
  for (int i = -nx; i <= nx; ++i) {
    for (int j = -ny; j <= ny; ++j) grid.push_back(b.center + step * Eigen::Vector2d(i, j));
  }
  std::stable_sort(grid.begin(), grid.end(), [&](const auto& p, const auto& q) {
    return (p - b.center).squaredNorm() < (q - b.center).squaredNorm();
  });
  return grid;
}

// A place pose of the held dish low over the floor (its lowest corner place_height above
// it; level first, then tilted about the tool y by tilt_step up to max_tilt), and the lift
// after release, both collision-free (the lift motion densely checked without the dish).
PlacePose FindPlacePose(const Pr2Model& model, const MovingArm& moving, const ArmVector& q_now,
                        const WorkspaceGeometry& world, const RecoveryOptions& o) {
  PlacePose r;
  const Eigen::Isometry3d dish_now =
      model.ForwardKinematics(moving.arm, q_now) * moving.tool_to_object;
  const Eigen::Vector3d x = dish_now.linear().col(0);
  const double yaw0 = std::atan2(x.y(), x.x());
  const Eigen::Vector3d& half = moving.object_half;
  MovingArm bare = moving;
  bare.holding = false;
  const auto grid = PlaceGrid(world.basin, o.grid_step);
  const int tilts = static_cast<int>(std::floor(o.max_tilt / o.tilt_step + 1e-9));
  for (int m = 0; m <= tilts; ++m) {
    const double tilt = m * o.tilt_step;
    const double z = world.basin.floor_z + o.place_height + half.x() * std::sin(tilt) +
                     half.z() * std::cos(tilt);
    for (int k = 0; k <= 2 * o.yaw_steps; ++k) {
      const int n = (k + 1) / 2 * (k % 2 == 1 ? 1 : -1);  // 0, +1, -1, +2, ...
      const double yaw = yaw0 + n * o.yaw_step;
      for (const Eigen::Vector2d& xy : grid) {
        CollisionBox dish{"dish", Eigen::Isometry3d::Identity(), half};
        dish.pose.translation() << xy.x(), xy.y(), z;
        dish.pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(tilt, Eigen::Vector3d::UnitY()))
                                 .toRotationMatrix();
        const Eigen::Vector3d flat(half.x() * std::cos(tilt) + half.z() * std::sin(tilt), half.y(),
                                   half.z());
        if (!FootprintInside(world.basin, xy, yaw, flat, o.wall_margin)) continue;
        bool blocked = false;
        for (const auto& b : world.boxes)
          blocked = blocked || BoxBoxCollide(dish, b, o.plan.clearance);
        if (blocked) continue;
        if (r.ik_solves >= o.max_ik_solves) return r;
        ++r.ik_solves;
        const Eigen::Isometry3d tool = dish.pose * moving.tool_to_object.inverse();
        // Warm starts: the current angles, then the upper arm rolled (the arm's redundancy
        // moves the elbow over the walls).
        IkResult ik;
        std::string what;
        bool found = false;
        for (double roll : o.elbow_rolls) {
          ArmVector warm = q_now;
          warm[2] += roll;
          ++r.ik_solves;
          ik = SolveIk(model, moving.arm, tool, model.ClampPosition(moving.arm, warm), o.ik);
          if (!ik.ok()) {
            ++r.ik_failures;
          } else if (Collides(model, moving, ik.q, world, o.plan.clearance, &what)) {
            ++r.collisions[what];
          } else {
            found = true;
            break;
          }
        }
        if (!found) continue;
        Eigen::Isometry3d up = tool;
        up.translation().z() += o.lift;
        const IkResult lift = SolveIk(model, moving.arm, up, ik.q, o.ik);
        if (!lift.ok()) {
          ++r.ik_failures;
          continue;
        }
        if (DenseCheck(model, bare, {ik.q, lift.q}, world, o.plan.clearance, o.plan.check_step,
                       &what) >= 0) {
          ++r.collisions["lift: " + what.substr(what.find(':') + 2)];
          continue;
        }
        r.ok = true;
        r.place = ik.q;
        r.lift = lift.q;
        r.tilt = tilt;
        return r;
      }
    }
  }
  return r;
}

// Sends the path at the driver's stream: every waypoint is a command point, each segment
// split into ceil(duration / period) equal steps, one CommandArm(.., period) per period.
int ExecutePath(Pr2Driver& driver, Arm arm, const std::vector<ArmVector>& path,
                const RecoveryOptions& o, int* clamped) {
  const std::vector<double> t = TimeParameterise(driver.model(), arm, path, o.speed_fraction);
  int commands = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const int n = std::max(1, static_cast<int>(std::ceil((t[i] - t[i - 1]) / o.period - 1e-9)));
    for (int k = 1; k <= n; ++k) {
      const CommandReport sent =
          driver.CommandArm(arm, path[i - 1] + (path[i] - path[i - 1]) * (double(k) / n), o.period);
      if (clamped && (sent.position_clamped || sent.velocity_clamped)) ++*clamped;
      driver.Wait(o.period);
      ++commands;
    }
  }
  driver.Wait(o.settle);
  return commands;
}

// Fails the report with a message (returns it for `return Abort(...)`).
RecoveryReport& Abort(RecoveryReport& r, const std::string& message) {
  r.ok = false;
  r.message = message;
  return r;
}

// Reads the joint state; false with the report's message set when the driver refuses it.
bool Read(Pr2Driver& driver, JointState* s, RecoveryReport* r) {
  std::string error;
  if (driver.ReadJointState(s, &error)) return true;
  r->message = "joint state: " + error;
  return false;
}

// Plans (adding to the report) and executes; false with a message on failure.
bool PlanAndGo(Pr2Driver& driver, const MovingArm& moving, const ArmVector& goal,
               const WorkspaceGeometry& world, const RecoveryOptions& o, const char* what,
               RecoveryReport* r) {
  JointState s;
  if (!Read(driver, &s, r)) return false;
  const ArmVector start = PlanningStart(driver.model(), moving.arm, s.arm_position(moving.arm));
  const PlanResult plan = PlanJointPath(driver.model(), moving, start, goal, world, o.plan);
  r->plan_seconds += plan.seconds;
  if (!plan.ok) {
    r->message = std::string(what) + " plan: " + plan.message;
    return false;
  }
  r->waypoints += static_cast<int>(plan.waypoints.size());
  r->path_length += plan.length;
  r->commands += ExecutePath(driver, moving.arm, plan.waypoints, o, &r->clamped_commands);
  return true;
}

// The end of a motion to `goal`: reads where the arm stopped; ok when within goal_tolerance
// ("<done>", else "<moved> with error E rad").
RecoveryReport& Arrived(Pr2Driver& driver, Arm arm, const ArmVector& goal, const RecoveryOptions& o,
                        double t_start, const char* done, const char* moved, RecoveryReport* r) {
  JointState s;
  if (!Read(driver, &s, r)) return *r;
  r->final_error = MaxAbs(driver.model().UnwrapNear(arm, s.arm_position(arm), goal) - goal);
  r->seconds = driver.Now() - t_start;
  r->ok = r->final_error <= o.goal_tolerance;
  r->message =
      r->ok ? done
            : std::string(moved) + " with error " + core::NumberText(r->final_error) + " rad";
  return *r;
}

}  // namespace

RecoveryReport PlaceDishAndReturn(Pr2Driver& driver, const RecoveryOptions& o,
                                  const WorkspaceGeometry& world_in, const ArmVector& initial) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("RecoveryOptions: " + error);
  if (!initial.allFinite()) throw std::invalid_argument("PlaceDishAndReturn: initial not finite");
  RecoveryReport r;
  const Pr2Model& model = driver.model();
  const double t_start = driver.Now();
  JointState s;
  if (!Read(driver, &s, &r)) return r;
  ObjectBox box;
  if (!driver.GetObjectBox(&box, &error)) return Abort(r, "object box: " + error);
  // The world as the planner sees it: the map plus the other arm where it is now.
  WorkspaceGeometry world = world_in;
  const Arm other = o.arm == Arm::kRight ? Arm::kLeft : Arm::kRight;
  world.AddArm(model, other, s.arm_position(other), "other");
  MovingArm moving{o.arm, o.shape, true,
                   model.ForwardKinematics(o.arm, s.arm_position(o.arm)).inverse() * BoxPose(box),
                   box.size / 2};
  const auto t_search = std::chrono::steady_clock::now();
  const PlacePose place = FindPlacePose(model, moving, s.arm_position(o.arm), world, o);
  r.search_seconds = core::SecondsSince(t_search);
  if (!place.ok) {
    return Abort(r, "no collision-free place pose (" + place.Summary() + ")");
  }
  r.place = place.place;
  r.place_tilt = place.tilt;
  if (!PlanAndGo(driver, moving, place.place, world, o, "place", &r)) return r;
  // Release only here, low over the floor, once the (soft) arm has settled and the box
  // recognised is of the resting dish.
  driver.Wait(o.settle);
  if (driver.GetObjectBox(&box)) {
    r.release_height = LowestPoint(BoxPose(box), box.size / 2) - world.basin.floor_z;
  }
  if (!driver.SetGripper(o.arm, true, &error)) return Abort(r, "opening the gripper: " + error);
  driver.Wait(o.settle);
  moving.holding = false;
  r.commands += ExecutePath(driver, o.arm, {place.place, place.lift}, o, &r.clamped_commands);
  // Return: the placed dish becomes an obstacle when the lifted hand is clear of it.
  WorkspaceGeometry back = world;
  if (driver.GetObjectBox(&box)) {
    back.boxes.push_back({"placed_dish", BoxPose(box), box.size / 2});
    if (Collides(model, moving, place.lift, back, o.plan.clearance, nullptr)) back.boxes.pop_back();
  }
  if (!PlanAndGo(driver, moving, initial, back, o, "return", &r)) return r;
  r.collision_free_plan = true;
  return Arrived(driver, o.arm, initial, o, t_start, "placed and returned", "returned", &r);
}

RecoveryReport RetractArm(Pr2Driver& driver, const MovingArm& moving, const ArmVector& goal,
                          const RecoveryOptions& o, const WorkspaceGeometry& world_in) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("RecoveryOptions: " + error);
  if (!goal.allFinite()) throw std::invalid_argument("RetractArm: goal not finite");
  RecoveryReport r;
  const Pr2Model& model = driver.model();
  const double t_start = driver.Now();
  JointState s;
  if (!Read(driver, &s, &r)) return r;
  // The world: the map, the other arm where it is now and the dish it holds.
  WorkspaceGeometry world = world_in;
  const Arm other = moving.arm == Arm::kRight ? Arm::kLeft : Arm::kRight;
  world.AddArm(model, other, s.arm_position(other), "other");
  ObjectBox box;
  if (driver.GetObjectBox(&box)) world.boxes.push_back({"held_dish", BoxPose(box), box.size / 2});
  // A straight lift first: the tool may rest on the dish, where every state is "in collision".
  const ArmVector q0 = s.arm_position(moving.arm);
  Eigen::Isometry3d up = model.ForwardKinematics(moving.arm, q0);
  up.translation().z() += o.lift;
  const IkResult lift = SolveIk(model, moving.arm, up, q0, o.ik);
  if (!lift.ok()) return Abort(r, "retract: no IK for the straight lift");
  r.commands += ExecutePath(driver, moving.arm, {q0, lift.q}, o, &r.clamped_commands);
  if (!PlanAndGo(driver, moving, goal, world, o, "retract", &r)) return r;
  r.collision_free_plan = true;
  return Arrived(driver, moving.arm, goal, o, t_start, "retracted", "retracted", &r);
}

bool ShutFaucet(Pr2Driver& driver, const SinkGeometry& sink, const ArmVector& rest, double period,
                int move_steps, const IkOptions& ik, std::string* message) {
  if (!rest.allFinite()) throw std::invalid_argument("ShutFaucet: rest not finite");
  const int m = std::max(1, move_steps);
  // 2 m + 4 steps: a single visit (PlanFaucet's on and off visits coincide).
  const FaucetPlan plan = PlanFaucet(driver.model(), rest, sink, 2 * m + 4, m, ik);
  bool off = false;
  std::string why;
  for (int k = 0; k < static_cast<int>(plan.targets.size()); ++k) {
    const CommandReport sent = driver.CommandArm(Arm::kLeft, plan.targets[k], period);
    if (!sent.accepted) why = "command refused: " + sent.error;
    driver.Wait(period);
    if (!off && (k == plan.on_step || k == plan.on_step + 1)) off = driver.SetFaucet(false, &why);
  }
  if (message) *message = off ? "water off" : "water not switched off: " + why;
  return off;
}

}  // namespace assistopt::robot::washing
