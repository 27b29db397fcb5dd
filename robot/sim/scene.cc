#include "robot/sim/scene.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace assistopt::robot::sim {
namespace {

std::string V(const Eigen::Vector3d& v) {
  std::ostringstream os;
  os.precision(9);
  os << v.x() << " " << v.y() << " " << v.z();
  return os.str();
}

// Combined inertial of the link masses on one joint body: masses and COMs from
// pr2_description; each link's own inertia approximated by a solid cylinder along x
// (radius 0.05 m, length ~ twice its COM offset), plus the parallel-axis terms.
std::string Inertial(const Pr2Model& model, Arm arm, int joint) {
  double mass = 0;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& l : model.link_masses(arm)) {
    if (l.joint != joint) continue;
    mass += l.mass;
    c += l.mass * l.com;
  }
  c /= mass;
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();
  for (const auto& l : model.link_masses(arm)) {
    if (l.joint != joint) continue;
    const double r = 0.05, len = std::max(0.05, 2 * std::abs(l.com.x()));
    Eigen::Matrix3d own = Eigen::Matrix3d::Zero();
    own(0, 0) = l.mass * r * r / 2;
    own(1, 1) = own(2, 2) = l.mass * (3 * r * r + len * len) / 12;
    const Eigen::Vector3d d = l.com - c;
    inertia += own + l.mass * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
  }
  std::ostringstream os;
  os.precision(9);
  os << "<inertial pos=\"" << V(c) << "\" mass=\"" << mass << "\" fullinertia=\"" << inertia(0, 0)
     << " " << inertia(1, 1) << " " << inertia(2, 2) << " " << inertia(0, 1) << " " << inertia(0, 2)
     << " " << inertia(1, 2) << "\"/>";
  return os.str();
}

// Visual geoms per link (no collisions: contype = conaffinity = 0 by default).
std::string LinkGeoms(int joint) {
  switch (joint) {
    case 0:
      return "<geom type=\"box\" size=\"0.1 0.1 0.15\" pos=\"0 0 -0.1\" rgba=\".6 .6 .65 1\"/>";
    case 2:
      return "<geom type=\"capsule\" fromto=\"0 0 0 0.4 0 0\" size=\"0.06\" rgba=\".7 .7 .75 1\"/>";
    case 4:
      return "<geom type=\"capsule\" fromto=\"0 0 0 0.321 0 0\" size=\"0.045\" rgba=\".7 .7 .75 "
             "1\"/>";
    case 6:
      return "<geom type=\"box\" size=\"0.05 0.04 0.03\" pos=\"0.06 0 0\" rgba=\".3 .3 .35 1\"/>"
             "<geom type=\"box\" size=\"0.035 0.008 0.012\" pos=\"0.15 0.025 0\" rgba=\".2 .2 .2 "
             "1\"/>"
             "<geom type=\"box\" size=\"0.035 0.008 0.012\" pos=\"0.15 -0.025 0\" rgba=\".2 .2 .2 "
             "1\"/>";
    default:
      return "";
  }
}

std::string DishGeoms(const DishSpec& d) {
  std::ostringstream os;
  os.precision(9);
  const double t = d.thickness(), zb = -d.height / 2 + t / 2;
  const double a = d.depth / 2, b = d.width / 2;
  const std::string common =
      "contype=\"1\" conaffinity=\"6\" group=\"1\" friction=\"0.6 0.01 0.001\" density=\"" +
      std::to_string(d.density) + "\" rgba=\"" + std::to_string(d.color.x()) + " " +
      std::to_string(d.color.y()) + " " + std::to_string(d.color.z()) + " 1\"";
  int n = 0;
  auto box = [&](double x, double y, double z, double hx, double hy, double hz, double yaw) {
    os << "<geom name=\"dish_" << n++ << "\" type=\"box\" pos=\"" << x << " " << y << " " << z
       << "\" size=\"" << hx << " " << hy << " " << hz << "\" euler=\"0 0 " << yaw << "\" "
       << common << "/>";
  };
  switch (d.shape) {
    case DishShape::kRound:
    case DishShape::kPolygon:
      if (std::abs(a - b) < 1e-9) {
        os << "<geom name=\"dish_" << n++ << "\" type=\"cylinder\" pos=\"0 0 " << zb << "\" size=\""
           << a << " " << t / 2 << "\" " << common << "/>";
        break;
      }
      [[fallthrough]];
    case DishShape::kEllipse:
      os << "<geom name=\"dish_" << n++ << "\" type=\"ellipsoid\" pos=\"0 0 " << zb << "\" size=\""
         << a << " " << b << " " << t / 2 << "\" " << common << "/>";
      break;
    case DishShape::kStar:
      os << "<geom name=\"dish_" << n++ << "\" type=\"ellipsoid\" pos=\"0 0 " << zb << "\" size=\""
         << 0.55 * a << " " << 0.55 * b << " " << t / 2 << "\" " << common << "/>";
      for (int k = 0; k < 5; ++k) {
        const double th = 2 * M_PI * k / 5;
        const double rx = 0.5 * a * std::cos(th), ry = 0.5 * b * std::sin(th);
        box(rx, ry, zb, 0.5 * std::hypot(a * std::cos(th), b * std::sin(th)), 0.18 * a, t / 2, th);
      }
      break;
    case DishShape::kRectangle:
      box(0, 0, zb, a, b, t / 2, 0);
      break;
    case DishShape::kFork: {
      const double head0 = a - 0.35 * d.depth, tine0 = a - 0.18 * d.depth;
      const double hw = std::max(0.3 * d.width, 0.008) / 2;
      box((-a + head0) / 2, 0, zb, (head0 + a) / 2, hw, t / 2, 0);
      box((head0 + tine0) / 2, 0, zb, (tine0 - head0) / 2, b, t / 2, 0);
      for (int k = 0; k < 4; ++k) {
        const double y = -b + (k + 0.3) * (2 * b / 4);
        box((tine0 + a) / 2, y, zb, (a - tine0) / 2, 0.3 * (2 * b / 4), t / 2, 0);
      }
      break;
    }
    case DishShape::kSpoon: {
      const double bc = a - 0.2 * d.depth;
      const double hw = std::max(0.2 * d.width, 0.008) / 2;
      box((-a + bc) / 2, 0, zb, (bc + a) / 2, hw, t / 2, 0);
      os << "<geom name=\"dish_" << n++ << "\" type=\"ellipsoid\" pos=\"" << bc << " 0 " << zb
         << "\" size=\"" << 0.2 * d.depth << " " << b << " " << t / 2 << "\" " << common << "/>";
      break;
    }
  }
  if (d.walls) {
    const auto pts = d.Outline(24);
    const double wh = (d.height - t) / 2, wz = -d.height / 2 + t + wh;
    for (size_t i = 0; i < pts.size(); ++i) {
      const Eigen::Vector2d p0 = pts[i], p1 = pts[(i + 1) % pts.size()];
      const Eigen::Vector2d m = (p0 + p1) / 2, e = p1 - p0;
      box(m.x(), m.y(), wz, e.norm() / 2 + 0.002, 0.0025, wh, std::atan2(e.y(), e.x()));
    }
  }
  return os.str();
}

// Offscreen buffer at least the image size (MuJoCo refuses larger viewports), the
// headlight (on the camera) dimmer than MuJoCo's default so the sink light shapes the view.
std::string Visual(const CameraOptions& c) {
  std::ostringstream os;
  os << "<visual><global offwidth=\"" << c.width << "\" offheight=\"" << c.height << "\"/>"
     << "<quality shadowsize=\"" << c.shadow_size << "\" offsamples=\"" << c.multisamples << "\"/>"
     << "<headlight ambient=\".25 .25 .25\" diffuse=\".45 .45 .45\" specular=\".1 .1 .1\"/>"
     << "</visual>\n";
  return os.str();
}

// The head camera (MuJoCo camera axes: x right, y up, looking along -z, so its xyaxes
// are the optical frame's x and -y), a floor and a lamp above the basin.
// The collision class of the static scene (the sink, the faucet, the floor): it collides with
// the dishes (contype 1, conaffinity 6) and nothing else.
constexpr const char* kStaticCollider = "contype=\"4\" conaffinity=\"1\"";

std::string CameraAndLights(const Pr2Model& model, const SceneOptions& o) {
  const Eigen::Isometry3d optical = HeadCameraPose(model, o.camera);
  const Eigen::Vector3d x = optical.linear().col(0), y = -optical.linear().col(1);
  const SinkLayout& k = o.sink;
  std::ostringstream os;
  os.precision(12);
  os << "<camera name=\"head_camera\" mode=\"fixed\" pos=\"" << V(optical.translation())
     << "\" xyaxes=\"" << V(x) << " " << V(y) << "\" fovy=\"" << o.camera.fovy * 180.0 / M_PI
     << "\"/>\n";
  // The room's floor stops a dish that falls out of the basin (as the sink's geoms do; nothing
  // else collides with it): without it such a dish fell for the rest of the episode, and one
  // flat bowl's mean box error read 6765 m (results/robot/wary_live_zero).
  os << "<geom name=\"floor\" type=\"plane\" size=\"3 3 0.1\" " << kStaticCollider
     << " rgba=\".42 .4 .37 1\"/>\n";
  os << "<light name=\"sink_light\" pos=\"" << k.basin_center.x() - 0.1 << " " << k.basin_center.y()
     << " 2.2\" dir=\"0.05 0 -1\" directional=\"false\" castshadow=\"true\" "
     << "diffuse=\".55 .55 .55\" specular=\".2 .2 .2\" attenuation=\"1 0 0\" cutoff=\"60\"/>\n";
  return os.str();
}

}  // namespace

bool SceneOptions::IsValid(std::string* error) const {
  if (!(timestep > 0 && timestep <= 0.01)) {
    if (error) *error = "timestep = " + std::to_string(timestep) + " s is outside (0, 0.01]";
    return false;
  }
  try {
    FindDish(dish);
  } catch (const std::invalid_argument& e) {
    if (error) *error = e.what();
    return false;
  }
  if (!(armature.array() > 0).all()) {
    if (error) *error = "armature must be > 0 for every joint";
    return false;
  }
  return camera.IsValid(error);
}

std::string BuildSceneXml(const Pr2Model& model, const SceneOptions& o) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("SceneOptions: " + error);
  const DishSpec& dish = FindDish(o.dish);
  const JointLimits* lims[2] = {&model.limits(Arm::kRight), &model.limits(Arm::kLeft)};
  const ArmVector damping = (ArmVector() << 10, 10, 0.1, 1.0, 0.1, 0.1, 0.1).finished();  // URDF
  std::ostringstream x;
  x.precision(9);
  x << "<mujoco model=\"pr2_washing\">\n<compiler angle=\"radian\" autolimits=\"true\"/>\n"
    << "<option timestep=\"" << o.timestep << "\" gravity=\"0 0 -9.81\" integrator=\"Euler\"/>\n"
    << "<default><geom contype=\"0\" conaffinity=\"0\" condim=\"3\" solref=\"0.004 "
       "1\"/></default>\n"
    << Visual(o.camera) << "<worldbody>\n"
    << CameraAndLights(model, o);
  // Base and torso (visual only).
  x << "<geom type=\"box\" size=\"0.33 0.33 0.13\" pos=\"0 0 0.18\" rgba=\".4 .4 .45 1\"/>";
  x << "<geom type=\"box\" size=\"0.1 0.15 0.35\" pos=\""
    << V(model.TorsoOrigin() + Eigen::Vector3d(-0.1, 0, -0.2)) << "\" rgba=\".5 .5 .55 1\"/>\n";
  for (Arm arm : {Arm::kRight, Arm::kLeft}) {
    const char p = ArmPrefix(arm);
    for (int j = 0; j < kArmDof; ++j) {
      Eigen::Vector3d origin = Pr2Model::JointOrigin(arm, j);
      if (j == 0) origin += model.TorsoOrigin();
      const Eigen::Vector3d axis = Pr2Model::JointAxis(j);
      x << "<body name=\"" << p << "_" << JointBaseNames()[j] << "_link\" pos=\"" << V(origin)
        << "\">";
      x << "<joint name=\"" << JointName(arm, j) << "\" type=\"hinge\" axis=\"" << V(axis) << "\"";
      if (!lims[static_cast<int>(arm)]->continuous[j]) {
        x << " range=\"" << lims[static_cast<int>(arm)]->lower[j] << " "
          << lims[static_cast<int>(arm)]->upper[j] << "\"";
      }
      x << " damping=\"" << damping[j] << "\" armature=\"" << o.armature[j] << "\"/>";
      x << Inertial(model, arm, j) << LinkGeoms(j) << "\n";
    }
    x << "<site name=\"" << p << "_gripper_tool_frame\" pos=\"" << Pr2Model::kToolOffset
      << " 0 0\" size=\"0.01\"/>";
    if (arm == Arm::kLeft) {
      const SpongeGeometry& s = o.sponge;
      x << "<geom name=\"sponge\" type=\"box\" pos=\"" << Pr2Model::kToolOffset + s.center_x
        << " 0 0\" size=\"" << s.half_thickness << " " << s.half_length << " " << s.half_width
        << "\" mass=\"" << s.mass
        << "\" contype=\"2\" conaffinity=\"0\" friction=\"0.8 0.01 0.001\" solref=\"0.02 1\" "
           "solimp=\"0.8 0.95 0.01\" rgba=\".95 .85 .2 1\"/>";
    }
    for (int j = 0; j < kArmDof; ++j) x << "</body>";
    x << "\n";
  }
  // Sink: floor and four walls; faucet post, spout arm, handle (static, collide with the dish).
  const SinkLayout& k = o.sink;
  const std::string sink = std::string(kStaticCollider) + " group=\"2\" rgba=\".55 .57 .6 1\"";
  const double wall = 0.02, h = (k.rim_z - k.floor_z) / 2, zc = (k.rim_z + k.floor_z) / 2;
  const Eigen::Vector2d c = k.basin_center, hh = k.basin_half;
  x << "<geom name=\"basin_floor\" type=\"box\" pos=\"" << c.x() << " " << c.y() << " "
    << k.floor_z - wall << "\" size=\"" << hh.x() + 2 * wall << " " << hh.y() + 2 * wall << " "
    << wall << "\" " << sink << "/>";
  x << "<geom name=\"basin_front\" type=\"box\" pos=\"" << c.x() - hh.x() - wall << " " << c.y()
    << " " << zc << "\" size=\"" << wall << " " << hh.y() + 2 * wall << " " << h << "\" " << sink
    << "/>";
  x << "<geom name=\"basin_back\" type=\"box\" pos=\"" << c.x() + hh.x() + wall << " " << c.y()
    << " " << zc << "\" size=\"" << wall << " " << hh.y() + 2 * wall << " " << h << "\" " << sink
    << "/>";
  x << "<geom name=\"basin_right\" type=\"box\" pos=\"" << c.x() << " " << c.y() - hh.y() - wall
    << " " << zc << "\" size=\"" << hh.x() << " " << wall << " " << h << "\" " << sink << "/>";
  x << "<geom name=\"basin_left\" type=\"box\" pos=\"" << c.x() << " " << c.y() + hh.y() + wall
    << " " << zc << "\" size=\"" << hh.x() << " " << wall << " " << h << "\" " << sink << "/>\n";
  const Eigen::Vector3d post(c.x() + hh.x() + 0.05, k.spout.y(), 0);
  x << "<geom name=\"faucet_post\" type=\"capsule\" fromto=\"" << post.x() << " " << post.y() << " "
    << k.rim_z << " " << post.x() << " " << post.y() << " " << k.spout.z() + 0.03
    << "\" size=\"0.015\" " << sink << "/>";
  x << "<geom name=\"faucet_spout\" type=\"capsule\" fromto=\"" << post.x() << " " << post.y()
    << " " << k.spout.z() + 0.03 << " " << k.spout.x() << " " << k.spout.y() << " "
    << k.spout.z() + 0.015 << "\" size=\"0.012\" " << sink << "/>";
  x << "<geom name=\"faucet_handle\" type=\"capsule\" fromto=\"" << post.x() << " " << post.y()
    << " " << k.spout.z() + 0.03 << " " << V(k.handle)
    << "\" size=\"0.008\" contype=\"0\" conaffinity=\"0\" "
    << "rgba=\".8 .2 .2 1\"/>\n";
  // The dish: a free body; its pose is set by the simulator at the grasp.
  x << "<body name=\"dish\" pos=\"0.5 -0.1 0.9\"><freejoint name=\"dish_free\"/>" << DishGeoms(dish)
    << "</body>\n";
  x << "</worldbody>\n</mujoco>\n";
  return x.str();
}

}  // namespace assistopt::robot::sim
