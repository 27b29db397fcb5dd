#include "robot/sim/sim_pr2.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <stdexcept>

#include "core/message.h"
#include "core/random.h"
#include "robot/ik.h"
#include "robot/sim/camera.h"

namespace assistopt::robot::sim {
namespace {

Eigen::Vector3d RotVec(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.angle() * aa.axis();
}

Eigen::Matrix3d ExpRot(const Eigen::Vector3d& w) {
  const double a = w.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, w / a).toRotationMatrix();
}

}  // namespace

bool GraspOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = "grasp." + m;
    return false;
  };
  if (!(grip_depth > 0 && grip_depth < 0.05))
    return fail("grip_depth = " + core::NumberText(grip_depth) + " m is outside (0, 0.05)");
  if (!(frequency > 0 && rot_frequency > 0)) return fail("frequency must be > 0");
  if (!(damping_ratio >= 0))
    return fail("damping_ratio = " + core::NumberText(damping_ratio) + " must be >= 0");
  if (!(max_force > 0 && max_torque > 0)) return fail("max_force and max_torque must be > 0");
  if (!(drop_slip > 0 && drop_rotation > 0)) return fail("drop_slip and drop_rotation must be > 0");
  if (!(min_stiffness >= 0 && std::isfinite(min_stiffness) && min_rot_stiffness >= 0 &&
        std::isfinite(min_rot_stiffness))) {
    return fail("min_stiffness = " + core::NumberText(min_stiffness) + " and min_rot_stiffness = " +
                core::NumberText(min_rot_stiffness) + " must be finite and >= 0");
  }
  if (integration == GraspIntegration::kExplicit && (min_stiffness > 0 || min_rot_stiffness > 0)) {
    // Floors made the explicit coupling unstable on the cutlery (robot/README.md, pitfalls).
    return fail("min_stiffness / min_rot_stiffness need integration: implicit");
  }
  return true;
}

bool WaterOptions::IsValid(std::string* error) const {
  if (rays < 1 || rays > 10000) {
    if (error) *error = "water.rays = " + std::to_string(rays) + " is outside [1, 10000]";
    return false;
  }
  if (!(period > 0 && stream_radius >= 0 && exit_speed >= 0)) {
    if (error) *error = "water.period must be > 0, stream_radius and exit_speed >= 0";
    return false;
  }
  return true;
}

unsigned long long StreamSeed(unsigned long long seed, SimStream stream) {
  unsigned long long z = seed ^ static_cast<unsigned long long>(stream);
  z += 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}
unsigned long long SimOptions::SceneSeed() const {
  return scene_seed ? scene_seed : StreamSeed(seed, SimStream::kScene);
}
unsigned long long SimOptions::PerceptionSeed() const {
  return perception_seed ? perception_seed : StreamSeed(seed, SimStream::kPerception);
}

bool SimOptions::IsValid(std::string* error) const {
  try {
    FindDish(object);
  } catch (const std::invalid_argument& e) {
    if (error) *error = e.what();
    return false;
  }
  SceneOptions s = scene;
  s.dish = object;
  std::string sub;
  if (!s.IsValid(&sub)) {
    if (error) *error = "scene: " + sub;
    return false;
  }
  if (!((counterbalance.array() >= 0).all() && (counterbalance.array() <= 1.2).all())) {
    if (error) *error = "counterbalance fractions must be in [0, 1.2]";
    return false;
  }
  if (!(grasp_jitter >= 0 && grasp_jitter <= 0.01 && grasp_yaw_jitter >= 0 &&
        grasp_yaw_jitter <= 0.3)) {
    if (error) *error = "grasp_jitter must be in [0, 0.01] m and grasp_yaw_jitter in [0, 0.3] rad";
    return false;
  }
  if (!(effort_noise >= 0)) {
    if (error) *error = "effort_noise = " + core::NumberText(effort_noise) + " must be >= 0";
    return false;
  }
  if (!(state_period >= scene.timestep && state_period <= 0.1)) {
    if (error)
      *error = "state_period = " + core::NumberText(state_period) + " s must be in [timestep, 0.1]";
    return false;
  }
  if (!(box_noise_position >= 0 && box_noise_angle >= 0 && settle_time >= 0)) {
    if (error) *error = "box noise and settle_time must be >= 0";
    return false;
  }
  if (!(box_noise_size >= 0 && box_noise_size < 0.1)) {
    if (error)
      *error = "box_noise_size = " + core::NumberText(box_noise_size) + " m is outside [0, 0.1)";
    return false;
  }
  if (!(box_latency >= 0 && box_latency <= 2)) {
    if (error) *error = "box_latency = " + core::NumberText(box_latency) + " s is outside [0, 2]";
    return false;
  }
  if (!(sponge_force_window > 0 && sponge_force_window <= 1)) {
    if (error)
      *error =
          "sponge_force_window = " + core::NumberText(sponge_force_window) + " s is outside (0, 1]";
    return false;
  }
  if (!grasp.IsValid(error) || !water.IsValid(error)) return false;
  if (!surface.IsValid(&sub)) {
    if (error) *error = "surface: " + sub;
    return false;
  }
  if (!person.IsValid(&sub)) {
    if (error) *error = "person: " + sub;
    return false;
  }
  return driver.IsValid(error);
}

struct SimPr2::Impl {
  const Pr2Model& model;
  SimOptions o;
  DishSpec dish;
  mjModel* m = nullptr;
  mjData* d = nullptr;
  core::Rng rng;        // perception stream (effort and box noise)
  core::Rng scene_rng;  // scene stream (grasp pose, water rays)
  DishSurface surface;
  SimulatedPerson person;
  // (time, |F|, |M|) of the person's hold, the larger hand's, at each physics step with one;
  // the last 4 s (PersonWrenchBetween).
  std::deque<std::array<double, 3>> person_wrench;
  WashPhase phase = WashPhase::kIdle;
  // Perception streams, apart from the scene's `rng` so that taking images or boxes never
  // changes the physics: seed * 0x9E3779B97F4A7C15 (2^64 / golden ratio) + 3 (image
  // noise) and + 4 (box recognition noise).
  core::Rng camera_rng, box_rng;
  std::unique_ptr<HeadCamera> camera;  // made on the first GetCameraImage
  std::vector<CameraMarker> markers;
  double render_seconds = 0;
  // Dish pose history for the box latency, one sample per kBoxSamplePeriod.
  struct PoseSample {
    double t;
    Eigen::Vector3d p;
    Eigen::Quaterniond q;
  };
  static constexpr double kBoxSamplePeriod = 0.01;
  std::deque<PoseSample> box_history;
  double next_box_sample = 0;

  int qadr[2][kArmDof], vadr[2][kArmDof];
  int hand_body[2], tool_site[2];
  int dish_body = -1, dish_qadr = -1, dish_vadr = -1, dish_geom0 = 0, dish_geomn = 0,
      sponge_geom = -1;
  double mass = 0;

  // Controller state per arm.
  struct Segment {
    ArmVector from = ArmVector::Zero(), to = ArmVector::Zero();
    double t0 = 0, duration = 1;
  } seg[2];
  ArmVector integral[2] = {ArmVector::Zero(), ArmVector::Zero()};
  ArmVector tau[2] = {ArmVector::Zero(), ArmVector::Zero()};
  Eigen::Vector3d external[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};

  // Grasp.
  bool held = false;
  Eigen::Isometry3d grasp = Eigen::Isometry3d::Identity(), grasp0 = Eigen::Isometry3d::Identity();
  double slip = 0, slip_rot = 0;
  std::vector<mjtNum> jac_hand, jac_dish, jac_rel, minv_jac;  // implicit grasp scratch
  double grasp_load = 0, max_grasp_load = 0;  // friction-ellipse use (since the last view; all)
  std::deque<std::pair<double, double>> slip_history;  // (time, slip fraction), last 0.5 s
  // Task timers (SimMetrics): sponge above the band; meant to press but below it.
  double hard_time = 0, light_time = 0, press_time = 0;

  // Water.
  bool faucet = false;
  double faucet_on_since = 0;
  double next_water = 0;
  std::deque<std::pair<int, int>> recent;  // (hits, splashed) of the last casts
  // Sponge.
  double sponge_force = 0, max_sponge_force = 0, sponge_gap = 1;
  // The last sponge_force_window of physics-step forces (ring) and their sum.
  std::vector<double> force_window;
  size_t force_next = 0;
  double force_sum = 0, felt_force = 0;
  // State publishing.
  JointState published;
  std::deque<JointState> history;  // the last kJointStateHistory published states
  double next_publish = 0;
  double next_person = 0;
  long long steps = 0;
  double wall = 0;
  // Divergence (SimMetrics::diverged).
  bool diverged = false;
  double max_dish_speed = 0;

  Impl(const Pr2Model& mdl, const SimOptions& opts)
      : model(mdl),
        o(opts),
        dish(FindDish(opts.object)),
        rng(opts.PerceptionSeed()),
        scene_rng(opts.SceneSeed()),
        surface(dish, opts.surface, opts.SceneSeed() * 7919 + 17),
        person(opts.person),
        camera_rng(opts.seed * 0x9E3779B97F4A7C15ULL + 3),
        box_rng(opts.seed * 0x9E3779B97F4A7C15ULL + 4) {}
  ~Impl() {
    camera.reset();  // its GL scene refers to m
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }

  double dt() const { return m->opt.timestep; }

  Eigen::Isometry3d SitePose(int site) const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      t.translation()[r] = d->site_xpos[3 * site + r];
      for (int c = 0; c < 3; ++c) t.linear()(r, c) = d->site_xmat[9 * site + 3 * r + c];
    }
    return t;
  }
  Eigen::Isometry3d BodyPose(int body) const {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int r = 0; r < 3; ++r) {
      t.translation()[r] = d->xpos[3 * body + r];
      for (int c = 0; c < 3; ++c) t.linear()(r, c) = d->xmat[9 * body + 3 * r + c];
    }
    return t;
  }
  // Velocity (linear, angular; world) of a point rigidly attached to a body.
  void PointVelocity(int body, const Eigen::Vector3d& p, Eigen::Vector3d* v,
                     Eigen::Vector3d* w) const {
    mjtNum res[6];
    mj_objectVelocity(m, d, mjOBJ_BODY, body, res, 0);  // (rot, lin) at xipos, world axes
    const Eigen::Vector3d ang(res[0], res[1], res[2]), lin(res[3], res[4], res[5]);
    const Eigen::Vector3d com(d->xipos[3 * body], d->xipos[3 * body + 1], d->xipos[3 * body + 2]);
    *w = ang;
    *v = lin + ang.cross(p - com);
  }
  ArmVector ArmQ(int a) const {
    ArmVector q;
    for (int j = 0; j < kArmDof; ++j) q[j] = d->qpos[qadr[a][j]];
    return q;
  }
  ArmVector ArmQd(int a) const {
    ArmVector q;
    for (int j = 0; j < kArmDof; ++j) q[j] = d->qvel[vadr[a][j]];
    return q;
  }

  void Desired(int a, double t, ArmVector* q, ArmVector* qd) const {
    const Segment& s = seg[a];
    const double tau_n = std::clamp((t - s.t0) / s.duration, 0.0, 1.0);
    const double h = 3 * tau_n * tau_n - 2 * tau_n * tau_n * tau_n;
    const double dh = (t - s.t0) < s.duration ? (6 * tau_n - 6 * tau_n * tau_n) / s.duration : 0.0;
    *q = s.from + (s.to - s.from) * h;
    *qd = (s.to - s.from) * dh;
  }

  void PlaceDish() {
    const Eigen::Isometry3d tool = SitePose(tool_site[0]);
    const Eigen::Isometry3d pose = tool * grasp;
    const Eigen::Quaterniond q(pose.linear());
    for (int r = 0; r < 3; ++r) d->qpos[dish_qadr + r] = pose.translation()[r];
    d->qpos[dish_qadr + 3] = q.w();
    d->qpos[dish_qadr + 4] = q.x();
    d->qpos[dish_qadr + 5] = q.y();
    d->qpos[dish_qadr + 6] = q.z();
    for (int r = 0; r < 6; ++r) d->qvel[dish_vadr + r] = 0;
  }

  // Backward Euler on the grasp spring K and damper C between the dish and the hand, both
  // free to move: with A = J M^-1 J^T the inverse inertia of their relative motion at the
  // dish point (J = J_hand - J_dish, 6 x nv; the arm chain included), the wrench W on the
  // dish (-W on the hand) that the spring has at the end of the step solves
  //   W = K (e + h v') + C v',   v' = v_rel - h A W,
  // i.e. (I + h (K h + C) A) W = K e + (K h + C) v_rel. It stays bounded by what stops the
  // relative motion in one step, at any stiffness, so the floors can hold a 30 g spoon as
  // firmly as a plate. Damping: the ratio z of the spring on the dish alone (2 z sqrt(K M)).
  void ImplicitGraspWrench(const Eigen::Matrix3d& axes, const Eigen::Vector3d& principal,
                           const Eigen::Vector3d& point, const Eigen::Vector3d& dp,
                           const Eigen::Vector3d& dr, const Eigen::Vector3d& v_rel,
                           const Eigen::Vector3d& w_rel, Eigen::Vector3d* f, Eigen::Vector3d* t) {
    const double h = dt(), w = o.grasp.frequency, wr = o.grasp.rot_frequency,
                 z = o.grasp.damping_ratio;
    const double k = std::max(mass * w * w, o.grasp.min_stiffness);
    Eigen::Matrix<double, 6, 6> stiffness = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 6> damping = Eigen::Matrix<double, 6, 6>::Zero();
    stiffness.topLeftCorner<3, 3>().diagonal().setConstant(k);
    damping.topLeftCorner<3, 3>().diagonal().setConstant(2 * z * std::sqrt(k * mass));
    // Rotation on the principal axes (columns of `axes`, world): K_i = max(I_i wr^2, floor).
    Eigen::Vector3d kr, cr;
    for (int r = 0; r < 3; ++r) {
      const double inertia = std::max(principal[r], 1e-12);
      kr[r] = std::max(inertia * wr * wr, o.grasp.min_rot_stiffness);
      cr[r] = 2 * z * std::sqrt(kr[r] * inertia);
    }
    stiffness.bottomRightCorner<3, 3>() = axes * kr.asDiagonal() * axes.transpose();
    damping.bottomRightCorner<3, 3>() = axes * cr.asDiagonal() * axes.transpose();
    // J (rows: linear x y z, angular x y z), row-major as MuJoCo writes it.
    const int nv = m->nv;
    jac_hand.resize(6 * nv);
    jac_dish.resize(6 * nv);
    jac_rel.resize(6 * nv);
    minv_jac.resize(6 * nv);
    mjtNum pt[3] = {point[0], point[1], point[2]};
    mj_jac(m, d, jac_hand.data(), jac_hand.data() + 3 * nv, pt, hand_body[0]);
    mj_jac(m, d, jac_dish.data(), jac_dish.data() + 3 * nv, pt, dish_body);
    for (int i = 0; i < 6 * nv; ++i) jac_rel[i] = jac_hand[i] - jac_dish[i];
    mj_solveM(m, d, minv_jac.data(), jac_rel.data(), 6);  // rows of (M^-1 J^T)^T
    using RowMajor = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>;
    const Eigen::Map<const RowMajor> jr(jac_rel.data(), 6, nv), mj(minv_jac.data(), 6, nv);
    const Eigen::Matrix<double, 6, 6> a = jr * mj.transpose();
    Eigen::Matrix<double, 6, 1> e, v;
    e << dp, dr;
    v << v_rel, w_rel;
    const Eigen::Matrix<double, 6, 6> kc = stiffness * h + damping;
    const Eigen::Matrix<double, 6, 6> lhs = Eigen::Matrix<double, 6, 6>::Identity() + h * kc * a;
    const Eigen::Matrix<double, 6, 1> wrench = lhs.partialPivLu().solve(stiffness * e + kc * v);
    *f = wrench.head<3>();
    *t = wrench.tail<3>();
  }

  void ApplyGrasp() {
    if (!held) return;
    const Eigen::Isometry3d tool = SitePose(tool_site[0]);
    const Eigen::Isometry3d target = tool * grasp;
    const Eigen::Isometry3d pose = BodyPose(dish_body);
    Eigen::Vector3d vt, wt, vd, wd;
    PointVelocity(hand_body[0], target.translation(), &vt, &wt);
    PointVelocity(dish_body, pose.translation(), &vd, &wd);
    const double w = o.grasp.frequency, wr = o.grasp.rot_frequency, z = o.grasp.damping_ratio;
    // Rotational spring through the dish's inertia tensor (world axes), so every axis has
    // the natural frequency wr, thin cutlery included.
    Eigen::Matrix3d xi;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) xi(r, c) = d->ximat[9 * dish_body + 3 * r + c];
    }
    const Eigen::Vector3d principal(m->body_inertia[3 * dish_body],
                                    m->body_inertia[3 * dish_body + 1],
                                    m->body_inertia[3 * dish_body + 2]);
    const Eigen::Matrix3d inertia = xi * principal.asDiagonal() * xi.transpose();
    const Eigen::Vector3d dp = target.translation() - pose.translation();
    const Eigen::Vector3d dr = RotVec(target.linear() * pose.linear().transpose());
    Eigen::Vector3d f, t;
    if (o.grasp.integration == GraspIntegration::kExplicit) {
      f = mass * w * w * dp + 2 * z * mass * w * (vt - vd);
      t = inertia * (wr * wr * dr + 2 * z * wr * (wt - wd));
    } else {
      ImplicitGraspWrench(xi, principal, pose.translation(), dp, dr, vt - vd, wt - wd, &f, &t);
    }
    // Friction limit at the fingers (the tool point).
    const Eigen::Vector3d fingers = tool.translation();
    const Eigen::Vector3d tf = t + (pose.translation() - fingers).cross(f);
    const double lambda = std::hypot(f.norm() / o.grasp.max_force, tf.norm() / o.grasp.max_torque);
    grasp_load = std::max(grasp_load, lambda);  // the person feels it; reset at each view
    max_grasp_load = std::max(max_grasp_load, std::min(lambda, 1.0));
    if (lambda > 1.0) {
      f /= lambda;
      t /= lambda;
      // The anchor slides so that the spring carries only the limit.
      const Eigen::Vector3d p_new = pose.translation() + dp / lambda;
      const Eigen::Matrix3d r_new = ExpRot(dr / lambda) * pose.linear();
      Eigen::Isometry3d target_new = Eigen::Isometry3d::Identity();
      target_new.translation() = p_new;
      target_new.linear() = r_new;
      const Eigen::Isometry3d grasp_new = tool.inverse() * target_new;
      // Slip of the gripped edge point (the fingers, in the dish frame).
      const Eigen::Vector3d edge = grasp.inverse().translation();
      slip += (grasp * edge - grasp_new * edge).norm();
      slip_rot += RotVec(grasp_new.linear() * grasp.linear().transpose()).norm();
      grasp = grasp_new;
      if (slip > o.grasp.drop_slip || slip_rot > o.grasp.drop_rotation) held = false;
    }
    mjtNum ff[3], tt[3], pt[3];
    for (int r = 0; r < 3; ++r) {
      ff[r] = f[r];
      tt[r] = t[r];
      pt[r] = pose.translation()[r];
    }
    mj_applyFT(m, d, ff, tt, pt, dish_body, d->qfrc_applied);
    for (int r = 0; r < 3; ++r) {
      ff[r] = -f[r];
      tt[r] = -t[r];
    }
    mj_applyFT(m, d, ff, tt, pt, hand_body[0], d->qfrc_applied);
  }

  void Control() {
    PidGains g = Pr2Model::Gains();
    g.p = g.p.cwiseProduct(o.gain_scale);
    g.i = g.i.cwiseProduct(o.gain_scale);
    g.d = g.d.cwiseProduct(o.gain_scale);
    const double t = d->time;
    for (int a = 0; a < 2; ++a) {
      const Arm arm = static_cast<Arm>(a);
      const JointLimits& lim = model.limits(arm);
      ArmVector qdes, qddes;
      Desired(a, t, &qdes, &qddes);
      const ArmVector q = ArmQ(a), qd = ArmQd(a);
      ArmVector e = qdes - q;
      for (int j = 0; j < kArmDof; ++j) {
        if (lim.continuous[j]) e[j] = std::remainder(e[j], 2 * M_PI);
      }
      integral[a] += e * dt();
      for (int j = 0; j < kArmDof; ++j) {
        const double imax = g.i_clamp[j] / g.i[j];
        integral[a][j] = std::clamp(integral[a][j], -imax, imax);
      }
      ArmVector u =
          g.p.cwiseProduct(e) + g.d.cwiseProduct(qddes - qd) + g.i.cwiseProduct(integral[a]);
      u = u.cwiseMax(-lim.effort).cwiseMin(lim.effort);
      tau[a] = u;
      const ArmVector cb = o.counterbalance.cwiseProduct(model.GravityTorques(arm, q));
      for (int j = 0; j < kArmDof; ++j) d->qfrc_applied[vadr[a][j]] = u[j] + cb[j];
      // The person's hold (a wrench at the tool point) and fixed test forces.
      const Eigen::Isometry3d tool = SitePose(tool_site[a]);
      Eigen::Vector3d v, w;
      PointVelocity(hand_body[a], tool.translation(), &v, &w);
      Wrench push = person.Guide(arm, t, tool, v, w);
      LogPersonWrench(t, push);
      push.force += external[a];
      if (push.force.squaredNorm() > 0 || push.moment.squaredNorm() > 0) {
        mjtNum ff[3] = {push.force.x(), push.force.y(), push.force.z()};
        mjtNum tt[3] = {push.moment.x(), push.moment.y(), push.moment.z()};
        mjtNum pt[3] = {tool.translation().x(), tool.translation().y(), tool.translation().z()};
        mj_applyFT(m, d, ff, tt, pt, hand_body[a], d->qfrc_applied);
      }
    }
  }

  void LogPersonWrench(double t, const Wrench& w) {
    const double f = w.force.norm(), m_ = w.moment.norm();
    if (f == 0 && m_ == 0) return;
    if (!person_wrench.empty() && person_wrench.back()[0] == t) {  // the other hand, same step
      person_wrench.back()[1] = std::max(person_wrench.back()[1], f);
      person_wrench.back()[2] = std::max(person_wrench.back()[2], m_);
    } else {
      person_wrench.push_back({t, f, m_});
    }
    while (!person_wrench.empty() && person_wrench.front()[0] < t - 4.0) person_wrench.pop_front();
  }

  void Sponge() {
    double fsum = 0;
    Eigen::Vector3d psum = Eigen::Vector3d::Zero();
    for (int i = 0; i < d->ncon; ++i) {
      const mjContact& c = d->contact[i];
      const bool s1 = c.geom1 == sponge_geom, s2 = c.geom2 == sponge_geom;
      const int other = s1 ? c.geom2 : (s2 ? c.geom1 : -1);
      if (other < dish_geom0 || other >= dish_geom0 + dish_geomn) continue;
      mjtNum f6[6];
      mj_contactForce(m, d, i, f6);
      fsum += f6[0];
      psum += f6[0] * Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]);
    }
    sponge_force = fsum;
    max_sponge_force = std::max(max_sponge_force, fsum);
    Feel(fsum);
    const Eigen::Isometry3d dish_pose = BodyPose(dish_body);
    const Eigen::Vector3d n = dish_pose.linear().col(2);
    const Eigen::Isometry3d tool = SitePose(tool_site[1]);
    sponge_gap = SpongeGap(tool, dish_pose);
    if (felt_force > o.surface.force_high) hard_time += dt();
    if (fsum <= 1e-6) return;
    const Eigen::Vector3d p = psum / fsum;
    const double tilt = std::acos(std::clamp(-tool.linear().col(0).dot(n), -1.0, 1.0));
    Eigen::Vector3d vs, ws, vdp, wdp;
    PointVelocity(hand_body[1], p, &vs, &ws);
    PointVelocity(dish_body, p, &vdp, &wdp);
    Eigen::Vector3d rel = vs - vdp;
    rel -= rel.dot(n) * n;
    const Eigen::Vector3d local = dish_pose.inverse() * p;
    surface.Scrub(local.head<2>(), fsum, tilt, rel.norm(), dt());
  }

  void Water() {
    if (!faucet || d->time < next_water) return;
    next_water = d->time + o.water.period;
    const SinkLayout& k = o.scene.sink;
    const mjtByte groups[6] = {0, 1, 1, 0, 0, 0};
    const Eigen::Isometry3d pose = BodyPose(dish_body);
    const Eigen::Vector3d n_up = pose.linear().col(2);
    const double g = 9.81;
    int hits = 0, splashed = 0;
    for (int r = 0; r < o.water.rays; ++r) {
      const double rad = o.water.stream_radius * std::sqrt(scene_rng.Uniform()),
                   ang = scene_rng.Uniform(0, 2 * M_PI);
      const mjtNum pnt[3] = {k.spout.x() + rad * std::cos(ang), k.spout.y() + rad * std::sin(ang),
                             k.spout.z()};
      const mjtNum vec[3] = {0, 0, -1};
      int geom = -1;
      const mjtNum dist = mj_ray(m, d, pnt, vec, groups, 1, -1, &geom);
      const bool on_dish = dist >= 0 && geom >= dish_geom0 && geom < dish_geom0 + dish_geomn;
      if (!on_dish) {
        surface.CountRay(false, false);
        continue;
      }
      const Eigen::Vector3d p(pnt[0], pnt[1], pnt[2] - dist);
      const double speed = std::sqrt(o.water.exit_speed * o.water.exit_speed + 2 * g * dist);
      Eigen::Vector3d vdp, wdp;
      PointVelocity(dish_body, p, &vdp, &wdp);
      const Eigen::Vector3d n =
          n_up.z() >= 0 ? n_up : Eigen::Vector3d(-n_up);  // surface facing the stream
      const Eigen::Vector3d rel = Eigen::Vector3d(0, 0, -speed) - vdp;
      const Eigen::Vector3d vn = rel.dot(n) * n, vt = rel - vn;
      const double spray = 0.25 * vt.norm();
      const Eigen::Vector3d vout =
          vdp + 0.8 * vt - 0.3 * vn +
          spray * Eigen::Vector3d(scene_rng.Normal(), scene_rng.Normal(), scene_rng.Normal());
      bool out = false;
      if (p.z() > k.rim_z) {
        const double tf =
            (vout.z() + std::sqrt(vout.z() * vout.z() + 2 * g * (p.z() - k.rim_z))) / g;
        const Eigen::Vector2d land = p.head<2>() + vout.head<2>() * tf;
        const Eigen::Vector2d rel_land = land - k.basin_center;
        out =
            std::abs(rel_land.x()) > k.basin_half.x() || std::abs(rel_land.y()) > k.basin_half.y();
      }
      ++hits;
      splashed += out;
      surface.CountRay(true, out);
      if (n_up.z() >= 0) {  // the upper surface faces the stream
        const Eigen::Vector3d local = pose.inverse() * p;
        const Eigen::Vector3d g_local = pose.linear().transpose() * Eigen::Vector3d(0, 0, -1);
        surface.Wet(local.head<2>(), g_local.head<2>());
      }
    }
    recent.emplace_back(hits, splashed);
    const size_t keep = static_cast<size_t>(std::max(1.0, 0.5 / o.water.period));
    while (recent.size() > keep) recent.pop_front();
  }

  double RecentSplash() const {
    int h = 0, s = 0;
    for (const auto& [hh, ss] : recent) {
      h += hh;
      s += ss;
    }
    return h >= 5 ? static_cast<double>(s) / h : 0.0;
  }

  // Height of the sponge face's centre above the dish's upper surface, 1.0 when the centre
  // is not over the dish's box. The box, not the outline: a 6 cm sponge rests on a 2 cm fork
  // with its centre beside the outline, which reset the person's too-light timer at every
  // slide and hid light presses (the robot's intent is judged over the box as well).
  double SpongeGap(const Eigen::Isometry3d& tool, const Eigen::Isometry3d& dish_pose) const {
    const Eigen::Vector3d face = tool * Eigen::Vector3d(o.scene.sponge.face(), 0, 0);
    const Eigen::Vector3d local = dish_pose.inverse() * face;
    const double grow = o.sponge_over == SpongeOver::kFootprint
                            ? std::min(o.scene.sponge.half_length, o.scene.sponge.half_width)
                            : 0.0;
    const bool over = std::abs(local.x()) <= dish.depth / 2 + grow &&
                      std::abs(local.y()) <= dish.width / 2 + grow;
    return over ? local.z() - dish.surface_z() : 1.0;
  }

  // Moving mean of the sponge force over sponge_force_window (summed incrementally,
  // re-summed once per window so rounding cannot drift).
  void Feel(double f) {
    if (force_window.empty()) {
      const long n = std::max(1L, std::lround(o.sponge_force_window / dt()));
      force_window.assign(static_cast<size_t>(n), 0.0);
    }
    force_sum += f - force_window[force_next];
    force_window[force_next] = f;
    force_next = (force_next + 1) % force_window.size();
    if (force_next == 0) {
      force_sum = 0;
      for (double w : force_window) force_sum += w;
    }
    felt_force = std::max(0.0, force_sum / static_cast<double>(force_window.size()));
  }

  // What the person sees (10 Hz); also advances the task timers of SimMetrics.
  void Person() {
    if (d->time < next_person) return;
    next_person = d->time + 0.1;
    PersonView v;
    v.time = d->time;
    v.phase = phase;
    v.faucet_on = faucet;
    v.water_time = faucet ? d->time - faucet_on_since : 0;
    v.recent_splash = RecentSplash();
    v.coverage = surface.Coverage();
    if (phase == WashPhase::kRinse && faucet) v.dry = LargestDryRegion(surface);
    const Eigen::Isometry3d pose = BodyPose(dish_body);
    v.dish_rotation = pose.linear();
    v.dish_center = pose.translation();
    v.dish_half << dish.depth / 2, dish.width / 2;
    v.spout = o.scene.sink.spout;
    for (int a = 0; a < 2; ++a) v.tool[a] = SitePose(tool_site[a]);
    Eigen::Vector3d w;
    PointVelocity(hand_body[0], v.tool[0].translation(), &v.right_tool_velocity, &w);
    v.has_dirt = surface.DirtCentroid(&v.dirt_center);
    v.sponge_force = felt_force;
    v.sponge_gap = sponge_gap;
    // The robot's intent: where its left-arm command is taking the sponge, over the dish
    // where its right-arm command holds it. Against the actual dish (as at first), a
    // person pushing the soft-held dish 1-2 cm down made a shallow press look like a
    // lift: the press-time clock and the hold stopped just when the correction worked.
    const Eigen::Isometry3d held_dish =
        held ? Eigen::Isometry3d(model.ForwardKinematics(Arm::kRight, seg[0].to) * grasp)
             : BodyPose(dish_body);
    v.commanded_gap = SpongeGap(model.ForwardKinematics(Arm::kLeft, seg[1].to), held_dish);
    v.grasp_load = grasp_load;
    grasp_load = 0;
    v.grasp_slip_fraction = std::max(slip / o.grasp.drop_slip, slip_rot / o.grasp.drop_rotation);
    slip_history.emplace_back(d->time, v.grasp_slip_fraction);
    while (slip_history.size() > 1 && slip_history.front().first < d->time - 0.5 - 1e-9)
      slip_history.pop_front();
    const double span = d->time - slip_history.front().first;
    v.slip_rate = span > 0 ? (v.grasp_slip_fraction - slip_history.front().second) / span : 0.0;
    v.dropped = !held;
    if (phase == WashPhase::kScrub && v.commanded_gap < o.person.press_intent) {
      press_time += 0.1;
      if (felt_force < o.surface.force_low) light_time += 0.1;
    }
    person.Update(v);
  }

  void Publish() {
    if (d->time + 1e-9 < next_publish) return;
    next_publish = d->time + o.state_period;
    for (int a = 0; a < 2; ++a) {
      published.position.segment<kArmDof>(7 * a) = ArmQ(a);  // unwrapped, as the robot
      published.velocity.segment<kArmDof>(7 * a) = ArmQd(a);
      for (int j = 0; j < kArmDof; ++j) {
        published.effort[7 * a + j] =
            tau[a][j] + (o.effort_noise > 0 ? rng.Normal(0, o.effort_noise) : 0.0);
      }
    }
    published.stamp = d->time;
    history.push_back(published);
    if (history.size() > static_cast<size_t>(kJointStateHistory)) history.pop_front();
  }

  void RecordDishPose() {
    if (d->time + 1e-9 < next_box_sample) return;
    next_box_sample = d->time + kBoxSamplePeriod;
    const Eigen::Isometry3d pose = BodyPose(dish_body);
    box_history.push_back({d->time, pose.translation(), Eigen::Quaterniond(pose.linear())});
    while (box_history.size() > 2 && box_history[1].t < d->time - o.box_latency - 0.05) {
      box_history.pop_front();
    }
  }

  // Dish pose at time t, interpolated in the history (the live pose after its last
  // sample); before the oldest sample it is that sample. *at: the time it belongs to.
  Eigen::Isometry3d PastDishPose(double t, double* at) const {
    const Eigen::Isometry3d now = BodyPose(dish_body);
    if (box_history.empty() || t >= d->time) {
      *at = d->time;
      return now;
    }
    const auto later = std::upper_bound(box_history.begin(), box_history.end(), t,
                                        [](double v, const PoseSample& p) { return v < p.t; });
    Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
    if (later == box_history.begin()) {
      *at = later->t;
      pose.translation() = later->p;
      pose.linear() = later->q.toRotationMatrix();
      return pose;
    }
    const PoseSample& a = *(later - 1);
    const PoseSample b = later != box_history.end() ? *later
                                                    : PoseSample{d->time, now.translation(),
                                                                 Eigen::Quaterniond(now.linear())};
    const double w = b.t > a.t ? (t - a.t) / (b.t - a.t) : 0.0;
    *at = t;
    pose.translation() = (1 - w) * a.p + w * b.p;
    pose.linear() = a.q.slerp(w, b.q).toRotationMatrix();
    return pose;
  }

  // Issue 11: one L-BFGS rinse threw a dish 1272 m in 14 control steps (~2300 m/s), and its
  // box error then dominated the ablation's mean; the ablation leaves such episodes out of
  // the box-error means and counts them.
  void WatchDivergence() {
    const double speed = Eigen::Map<const Eigen::Vector3d>(d->qvel + dish_vadr).norm();
    if (std::isfinite(speed)) max_dish_speed = std::max(max_dish_speed, speed);
    const int warnings = d->warning[mjWARN_BADQACC].number + d->warning[mjWARN_BADQVEL].number +
                         d->warning[mjWARN_BADQPOS].number;
    diverged = diverged || PhysicsDiverged(speed, warnings);
  }

  void StepOnce() {
    const auto t0 = std::chrono::steady_clock::now();
    mju_zero(d->qfrc_applied, m->nv);
    if (o.grasp.integration == GraspIntegration::kImplicit) {
      // A stiff grasp needs the state of this step, not the one before the last
      // integration (which mj_step's kinematics still hold): a one-step-old deflection
      // made the stiff spring unstable on the cutlery. mj_step1 computes positions,
      // velocities and the factored inertia; the forces go in before mj_step2 integrates.
      mj_step1(m, d);
      Control();
      ApplyGrasp();
      mj_step2(m, d);
    } else {
      Control();  // kExplicit: as every committed result was simulated
      ApplyGrasp();
      mj_step(m, d);
    }
    ++steps;
    Sponge();
    Water();
    Person();
    Publish();
    RecordDishPose();
    WatchDivergence();
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
};

SimPr2::SimPr2(const Pr2Model& model, const SimOptions& options)
    : Pr2Driver(model, options.driver) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("SimOptions: " + error);
  impl_ = std::make_unique<Impl>(model, options);
  Impl& s = *impl_;
  s.o.scene.dish = options.object;
  const std::string xml = BuildSceneXml(model, s.o.scene);
  auto vfs = std::make_unique<mjVFS>();  // large (file name table): keep it off the stack
  mj_defaultVFS(vfs.get());
  if (mj_makeEmptyFileVFS(vfs.get(), "scene.xml", static_cast<int>(xml.size())) != 0) {
    throw std::runtime_error("SimPr2: cannot allocate the MuJoCo VFS");
  }
  const int file = mj_findFileVFS(vfs.get(), "scene.xml");
  std::memcpy(vfs->filedata[file], xml.data(), xml.size());
  char err[1000] = "";
  s.m = mj_loadXML("scene.xml", vfs.get(), err, sizeof(err));
  mj_deleteVFS(vfs.get());
  if (!s.m) throw std::runtime_error(std::string("SimPr2: MuJoCo rejected the scene: ") + err);
  s.d = mj_makeData(s.m);
  for (int a = 0; a < 2; ++a) {
    const Arm arm = static_cast<Arm>(a);
    for (int j = 0; j < kArmDof; ++j) {
      const int id = mj_name2id(s.m, mjOBJ_JOINT, JointName(arm, j).c_str());
      if (id < 0)
        throw std::runtime_error("SimPr2: joint " + JointName(arm, j) + " missing from the scene");
      s.qadr[a][j] = s.m->jnt_qposadr[id];
      s.vadr[a][j] = s.m->jnt_dofadr[id];
    }
    const std::string p(1, ArmPrefix(arm));
    s.hand_body[a] = mj_name2id(s.m, mjOBJ_BODY, (p + "_wrist_roll_link").c_str());
    s.tool_site[a] = mj_name2id(s.m, mjOBJ_SITE, (p + "_gripper_tool_frame").c_str());
  }
  s.dish_body = mj_name2id(s.m, mjOBJ_BODY, "dish");
  const int free = mj_name2id(s.m, mjOBJ_JOINT, "dish_free");
  s.dish_qadr = s.m->jnt_qposadr[free];
  s.dish_vadr = s.m->jnt_dofadr[free];
  s.dish_geom0 = s.m->body_geomadr[s.dish_body];
  s.dish_geomn = s.m->body_geomnum[s.dish_body];
  s.sponge_geom = mj_name2id(s.m, mjOBJ_GEOM, "sponge");
  s.mass = s.m->body_mass[s.dish_body];
  Reset(DefaultStart(model, Arm::kRight), DefaultStart(model, Arm::kLeft));
}

SimPr2::~SimPr2() = default;

ArmVector SimPr2::DefaultStart(const Pr2Model& model, Arm arm) {
  // Right: tool over the basin, gripper level (dish in front of it); left: at rest beside.
  Eigen::Isometry3d target = Eigen::Isometry3d::Identity();
  ArmVector warm;
  if (arm == Arm::kRight) {
    // Gripper yawed 45 deg to the left, so the held dish reaches in front of the robot.
    target.translation() << 0.48, -0.17, 0.86;
    target.linear() = Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    warm << -0.5, 0.3, -1.2, -1.4, 1.2, -0.8, 0.0;
  } else {
    target.translation() << 0.55, 0.35, 0.95;
    warm << 0.3, 0.3, 1.2, -1.4, -1.2, -0.8, 0.0;
  }
  const IkResult r = SolveIk(model, arm, target, warm, {.seed = 5});
  if (!r.ok()) throw std::runtime_error("SimPr2::DefaultStart: " + r.message);
  return r.q;
}

void SimPr2::Reset(const ArmVector& right, const ArmVector& left) {
  Impl& s = *impl_;
  const ArmVector qs[2] = {model().ClampPosition(Arm::kRight, right),
                           model().ClampPosition(Arm::kLeft, left)};
  for (int a = 0; a < 2; ++a) {
    for (int j = 0; j < kArmDof; ++j) {
      s.d->qpos[s.qadr[a][j]] = qs[a][j];
      s.d->qvel[s.vadr[a][j]] = 0;
    }
    s.seg[a] = {qs[a], qs[a], s.d->time, 1.0};
    s.integral[a].setZero();
  }
  mj_forward(s.m, s.d);
  const Eigen::Vector3d offset(s.dish.depth / 2 - s.o.grasp.grip_depth, 0,
                               s.dish.height / 2 - s.dish.thickness() / 2);
  // Where the fingers caught the dish (scene stream): a few mm and degrees each time.
  const double jx = s.scene_rng.Uniform(-1, 1), jy = s.scene_rng.Uniform(-1, 1),
               jyaw = s.scene_rng.Uniform(-1, 1);
  // The yaw turns the dish about the fingers, not about its centre.
  Eigen::Isometry3d shift = Eigen::Isometry3d::Identity();
  shift.translation() = offset + s.o.grasp_jitter * Eigen::Vector3d(jx, jy, 0);
  s.grasp = Eigen::AngleAxisd(s.o.grasp_yaw_jitter * jyaw, Eigen::Vector3d::UnitZ()) * shift;
  s.grasp0 = s.grasp;
  s.slip = s.slip_rot = 0;
  s.held = true;
  s.PlaceDish();
  mj_forward(s.m, s.d);
  s.box_history.clear();  // the dish was teleported: older poses are not its past
  s.next_box_sample = s.d->time;
  s.RecordDishPose();
  const double end = s.d->time + s.o.settle_time;
  while (s.d->time < end) s.StepOnce();
  s.grasp0 = s.grasp;  // settled grasp is the reference for displacement
  s.slip = s.slip_rot = 0;
  s.Publish();
}

bool SimPr2::ReadObjectBox(ObjectBox* box, std::string*) {
  Impl& s = *impl_;
  double at = 0;
  const Eigen::Isometry3d pose = s.PastDishPose(s.d->time - s.o.box_latency, &at);
  core::Rng& r = s.box_rng;
  box->position = pose.translation() +
                  s.o.box_noise_position * Eigen::Vector3d(r.Normal(), r.Normal(), r.Normal());
  const Eigen::Vector3d dw =
      s.o.box_noise_angle * Eigen::Vector3d(r.Normal(), r.Normal(), r.Normal());
  box->orientation = Eigen::Quaterniond(ExpRot(dw) * pose.linear()).normalized();
  if (box->orientation.w() < 0) box->orientation.coeffs() *= -1;
  const Eigen::Vector3d size(s.dish.depth, s.dish.width, s.dish.height);
  const Eigen::Vector3d dsize =
      s.o.box_noise_size * Eigen::Vector3d(r.Normal(), r.Normal(), r.Normal());
  box->size = (size + dsize).cwiseMax(0.001);
  box->stamp = at;
  return true;
}

bool SimPr2::ReadCameraImage(RgbImage* image, std::string* error) {
  Impl& s = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    if (!s.camera) s.camera = std::make_unique<HeadCamera>(s.m, s.o.scene.camera);
    s.camera->Render(s.d, s.surface, s.BodyPose(s.dish_body), s.markers, image);
  } catch (const std::runtime_error& e) {
    *error = e.what();
    return false;
  }
  AddSensorNoise(s.o.scene.camera.noise_std, &s.camera_rng, image);
  image->stamp = s.d->time;
  s.render_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return true;
}

void SimPr2::SetCameraMarkers(const std::vector<CameraMarker>& markers) {
  impl_->markers = markers;
}

CameraModel SimPr2::HeadCameraModel() const {
  const CameraOptions& c = impl_->o.scene.camera;
  CameraModel cam;
  cam.intrinsics = CameraIntrinsics::FromFovy(c.width, c.height, c.fovy);
  cam.pose = HeadCameraPose(model(), c);
  return cam;
}

double SimPr2::camera_render_seconds() const { return impl_->render_seconds; }

bool SimPr2::WriteFaucet(bool on, std::string* error) {
  Impl& s = *impl_;
  const Eigen::Vector3d tool = s.SitePose(s.tool_site[1]).translation();
  const double reach = (tool - s.o.scene.sink.handle).norm();
  if (reach > s.o.scene.sink.handle_reach) {
    *error = "left hand is " + core::NumberText(reach) + " m from the faucet handle (reach " +
             core::NumberText(s.o.scene.sink.handle_reach) + " m)";
    return false;
  }
  if (on && !s.faucet) s.faucet_on_since = s.d->time;
  s.faucet = on;
  return true;
}

bool SimPr2::WriteGripper(Arm arm, bool open, std::string*) {
  if (arm == Arm::kRight && open) impl_->held = false;
  return true;
}

double SimPr2::Now() const { return impl_->d->time; }

void SimPr2::Wait(double seconds) {
  const long n = std::lround(seconds / impl_->dt());
  for (long i = 0; i < n; ++i) impl_->StepOnce();
}

void SimPr2::Step() { impl_->StepOnce(); }

JointState SimPr2::LatestJointState() { return impl_->published; }

std::vector<JointState> SimPr2::JointStatesSince(double since) {
  std::vector<JointState> out;
  for (const JointState& s : impl_->history)
    if (s.stamp > since) out.push_back(s);
  return out;
}

bool SimPr2::SendArmCommand(Arm arm, const ArmVector& target, double duration, std::string*) {
  Impl& s = *impl_;
  const int a = static_cast<int>(arm);
  ArmVector q, qd;
  s.Desired(a, s.d->time, &q, &qd);
  s.seg[a] = {q, model().UnwrapNear(arm, target, q), s.d->time, duration};
  return true;
}

void SimPr2::SetPhase(WashPhase phase) { impl_->phase = phase; }
void SimPr2::AddPush(const AssistEvent& e) {
  // Pushes added by tests go through the same force path as the person's.
  impl_->person.AddPush(e);
}
const std::vector<AssistEvent>& SimPr2::assistance() const { return impl_->person.events(); }
bool SimPr2::AssistedBetween(double t0, double t1) const { return impl_->person.Active(t0, t1); }
Eigen::Vector2d SimPr2::PersonWrenchBetween(double t0, double t1) const {
  Eigen::Vector2d out = Eigen::Vector2d::Zero();
  for (const auto& [t, f, m] : impl_->person_wrench)
    if (t > t0 && t <= t1) out = out.cwiseMax(Eigen::Vector2d(f, m));
  return out;
}
const DishSurface& SimPr2::surface() const { return impl_->surface; }
const SinkLayout& SimPr2::sink() const { return impl_->o.scene.sink; }
const DishSpec& SimPr2::dish() const { return impl_->dish; }
double SimPr2::dish_mass() const { return impl_->mass; }
double SimPr2::SpongeForce() const { return impl_->sponge_force; }
double SimPr2::FeltSpongeForce() const { return impl_->felt_force; }
bool SimPr2::faucet_on() const { return impl_->faucet; }
bool SimPr2::holding() const { return impl_->held; }
void SimPr2::SetExternalForce(Arm arm, const Eigen::Vector3d& f) {
  impl_->external[static_cast<int>(arm)] = f;
}
Eigen::Isometry3d SimPr2::ToolPose(Arm arm) const {
  return impl_->SitePose(impl_->tool_site[static_cast<int>(arm)]);
}
Eigen::Isometry3d SimPr2::DishPose() const { return impl_->BodyPose(impl_->dish_body); }

SimMetrics SimPr2::Metrics() const {
  const Impl& s = *impl_;
  SimMetrics r;
  r.splash = s.surface.SplashShare();
  r.rays_hit = s.surface.rays_hit();
  r.rays_splashed = s.surface.rays_splashed();
  r.coverage = s.surface.Coverage();
  r.dirt_left = s.surface.DirtLeft();
  r.dish_displacement = (s.grasp.translation() - s.grasp0.translation()).norm();
  r.dish_rotation = RotVec(s.grasp.linear() * s.grasp0.linear().transpose()).norm();
  r.dropped = !s.held;
  r.max_sponge_force = s.max_sponge_force;
  r.hard_time = s.hard_time;
  r.light_time = s.light_time;
  r.press_time = s.press_time;
  r.max_grasp_load = s.max_grasp_load;
  r.slip_fraction = std::max(s.slip / s.o.grasp.drop_slip, s.slip_rot / s.o.grasp.drop_rotation);
  r.diverged = s.diverged;
  r.max_dish_speed = s.max_dish_speed;
  r.steps = s.steps;
  r.sim_time = s.d->time;
  r.wall_time = s.wall;
  return r;
}

}  // namespace assistopt::robot::sim
