#include "robot/sim/camera.h"

#include <GL/osmesa.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "core/message.h"

namespace assistopt::robot::sim {
namespace {

// Colours of the overlay (RGB in [0, 1]): dried food and a water film.
const Eigen::Vector3d kDirtRgb(0.45, 0.28, 0.1);
const Eigen::Vector3d kWaterRgb(0.35, 0.55, 0.95);
constexpr int kDirtLevels = 8;  // dirt quantised to 1/8 so neighbouring cells merge
// The overlay is flat rectangles (MuJoCo plane geoms with finite size): boxes, however
// thin, showed their dark side faces as speckles where a sliver covered a pixel centre.
// 0.1 mm above the surface: the depth buffer resolves ~2e-6 m at 0.7 m (24 bits, znear
// ~0.01 m), and the dish slab hides the rectangles from below.
constexpr double kOverlayLift = 1e-4;  // m

}  // namespace

bool CameraOptions::IsValid(std::string* error) const {
  std::ostringstream m;
  if (width < 16 || height < 16 || width > 4096 || height > 4096) {
    m << "camera.width x height = " << width << " x " << height << " is outside 16..4096";
  } else if (!(fovy > 0.05 && fovy < 3.0)) {
    m << "camera.fovy = " << fovy << " rad is outside (0.05, 3)";
  } else if (!eye_in_torso.allFinite() || !target.allFinite()) {
    m << "camera.eye_in_torso and camera.target must be finite";
  } else if (!(noise_std >= 0 && noise_std <= 64)) {
    m << "camera.noise_std = " << noise_std << " is outside [0, 64]";
  } else if (shadow_size < 64 || shadow_size > 8192) {
    m << "camera.shadow_size = " << shadow_size << " is outside [64, 8192]";
  } else if (multisamples < 0 || multisamples > 16) {
    m << "camera.multisamples = " << multisamples << " is outside [0, 16]";
  } else if (max_overlay_geoms < 0 || max_overlay_geoms > 100000) {
    m << "camera.max_overlay_geoms = " << max_overlay_geoms << " is outside [0, 100000]";
  } else {
    return true;
  }
  if (error) *error = m.str();
  return false;
}

Eigen::Isometry3d HeadCameraPose(const Pr2Model& model, const CameraOptions& options) {
  const Eigen::Vector3d eye = model.TorsoOrigin() + options.eye_in_torso;
  if ((options.target - eye).norm() < 1e-6) {
    throw std::invalid_argument("camera.target coincides with the camera position (" +
                                core::NumberText(eye.x()) + ", " + core::NumberText(eye.y()) +
                                ", " + core::NumberText(eye.z()) + ")");
  }
  return LookAt(eye, options.target);
}

namespace {
// OSMesa binds a context to the calling thread and MuJoCo's renderer keeps GL state in
// it; cameras of simulators running in different threads (the washing ablation runs
// episodes in parallel) take turns, so no two contexts are made, used or freed at once.
std::mutex& GlMutex() {
  static std::mutex mutex;
  return mutex;
}
}  // namespace

struct HeadCamera::Impl {
  const mjModel* m = nullptr;
  CameraOptions o;
  int camera_id = -1;
  OSMesaContext gl = nullptr;
  std::vector<unsigned char> gl_buffer;  // OSMesa's default framebuffer (RGBA)
  std::vector<unsigned char> pixels;     // mjr_readPixels output, bottom row first
  mjvScene scene;
  mjrContext context;
  mjvOption option;
  mjvPerturb perturb;
  mjvCamera camera;
  bool scene_made = false, context_made = false;
  int overlays = 0;
  bool truncated = false;

  ~Impl() {
    const std::lock_guard<std::mutex> lock(GlMutex());
    if (gl) OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, o.width, o.height);
    if (context_made) mjr_freeContext(&context);
    if (scene_made) mjv_freeScene(&scene);
    if (gl) OSMesaDestroyContext(gl);
  }

  void MakeCurrent() {
    if (!OSMesaMakeCurrent(gl, gl_buffer.data(), GL_UNSIGNED_BYTE, o.width, o.height)) {
      throw std::runtime_error("HeadCamera: OSMesaMakeCurrent failed for " +
                               std::to_string(o.width) + " x " + std::to_string(o.height));
    }
  }

  mjvGeom* NextGeom() {
    if (scene.ngeom >= scene.maxgeom) {
      truncated = true;
      return nullptr;
    }
    return scene.geoms + scene.ngeom++;
  }

  // One flat rectangle on the dish's upper surface covering cells (i, j0..j1) of row i.
  void AddRun(const DishSurface& s, const Eigen::Isometry3d& dish_pose, int i, int j0, int j1,
              int key) {
    if (overlays >= o.max_overlay_geoms) {
      truncated = true;
      return;
    }
    mjvGeom* g = NextGeom();
    if (!g) return;
    const DishSpec& dish = s.dish();
    const double cx = dish.depth / s.grid(), cy = dish.width / s.grid();
    const Eigen::Vector2d c = 0.5 * (s.CellCenter(i, j0) + s.CellCenter(i, j1));
    const Eigen::Vector3d p =
        dish_pose * Eigen::Vector3d(c.x(), c.y(), dish.surface_z() + kOverlayLift);
    const double dirt = static_cast<double>(key / 2) / kDirtLevels;
    Eigen::Vector3d rgb = dish.color;
    if (key % 2) rgb = 0.8 * rgb + 0.2 * kWaterRgb;
    rgb = (1 - 0.9 * dirt) * rgb + 0.9 * dirt * kDirtRgb;
    // size[2] of a plane is its rendering grid spacing: one cell per rectangle.
    const mjtNum size[3] = {cx / 2, cy * (j1 - j0 + 1) / 2, 1.0};
    const mjtNum pos[3] = {p.x(), p.y(), p.z()};
    mjtNum mat[9];
    const Eigen::Matrix3d r = dish_pose.linear();
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) mat[3 * a + b] = r(a, b);
    }
    const float rgba[4] = {static_cast<float>(rgb.x()), static_cast<float>(rgb.y()),
                           static_cast<float>(rgb.z()), 1.0f};
    mjv_initGeom(g, mjGEOM_PLANE, size, pos, mat, rgba);
    g->category = mjCAT_DECOR;
    ++overlays;
  }

  // The surface grid as runs of equal quantised (dirt, wet) along each row: opaque
  // rectangles in the mixed colour, so a cell looks like the old top view's pixel but lit in 3-D.
  void AddSurface(const DishSurface& s, const Eigen::Isometry3d& dish_pose) {
    if (!o.show_dirt && !o.show_water) return;
    const int n = s.grid();
    for (int i = 0; i < n; ++i) {
      int run_key = 0, run_start = 0;
      for (int j = 0; j <= n; ++j) {
        int key = 0;
        if (j < n && s.InOutline(i, j)) {
          const int q = o.show_dirt ? static_cast<int>(std::lround(s.Dirt(i, j) * kDirtLevels)) : 0;
          key = 2 * std::clamp(q, 0, kDirtLevels) + (o.show_water && s.Wet(i, j) ? 1 : 0);
        }
        if (key == run_key) continue;
        if (run_key != 0) AddRun(s, dish_pose, i, run_start, j - 1, run_key);
        run_key = key;
        run_start = j;
      }
    }
  }

  void AddMarkers(const std::vector<CameraMarker>& markers) {
    for (const CameraMarker& k : markers) {
      mjvGeom* g = NextGeom();
      if (!g) return;
      const mjtNum size[3] = {k.radius, k.radius, k.radius};
      const mjtNum pos[3] = {k.position.x(), k.position.y(), k.position.z()};
      const float rgba[4] = {static_cast<float>(k.rgb.x()), static_cast<float>(k.rgb.y()),
                             static_cast<float>(k.rgb.z()), 1.0f};
      mjv_initGeom(g, mjGEOM_SPHERE, size, pos, nullptr, rgba);
      g->category = mjCAT_DECOR;
      g->emission = 1.0f;  // unlit, so its pixels keep the marker colour
      g->specular = 0.0f;
    }
  }

  CameraModel Camera(const mjData* d) const {
    CameraModel c;
    c.intrinsics =
        CameraIntrinsics::FromFovy(o.width, o.height, m->cam_fovy[camera_id] * M_PI / 180.0);
    Eigen::Matrix3d r;
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) r(a, b) = d->cam_xmat[9 * camera_id + 3 * a + b];
    }
    c.pose = Eigen::Isometry3d::Identity();
    c.pose.linear() = r * Eigen::Vector3d(1, -1, -1).asDiagonal();
    c.pose.translation() << d->cam_xpos[3 * camera_id], d->cam_xpos[3 * camera_id + 1],
        d->cam_xpos[3 * camera_id + 2];
    return c;
  }
};

HeadCamera::HeadCamera(const mjModel_* model, const CameraOptions& options,
                       const std::string& camera_name)
    : impl_(std::make_unique<Impl>()) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("CameraOptions: " + error);
  Impl& s = *impl_;
  s.m = model;
  s.o = options;
  s.camera_id = mj_name2id(model, mjOBJ_CAMERA, camera_name.c_str());
  if (s.camera_id < 0) throw std::runtime_error("HeadCamera: no camera '" + camera_name + "'");
  if (model->vis.global.offwidth < options.width || model->vis.global.offheight < options.height) {
    throw std::runtime_error(
        "HeadCamera: the MJCF offscreen buffer " + std::to_string(model->vis.global.offwidth) +
        " x " + std::to_string(model->vis.global.offheight) + " is smaller than " +
        std::to_string(options.width) + " x " + std::to_string(options.height));
  }
  const std::lock_guard<std::mutex> lock(GlMutex());
  s.gl = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 0, nullptr);
  if (!s.gl) {
    throw std::runtime_error(
        "HeadCamera: OSMesaCreateContextExt(OSMESA_RGBA, 24, 8) failed (libosmesa6 missing?)");
  }
  s.gl_buffer.assign(static_cast<size_t>(options.width) * options.height * 4, 0);
  s.pixels.assign(static_cast<size_t>(options.width) * options.height * 3, 0);
  s.MakeCurrent();
  mjv_defaultScene(&s.scene);
  mjr_defaultContext(&s.context);
  mjv_defaultOption(&s.option);
  mjv_defaultPerturb(&s.perturb);
  mjv_defaultCamera(&s.camera);
  for (int g = 0; g < mjNGROUP; ++g) s.option.sitegroup[g] = 0;  // tool-frame sites unseen
  s.camera.type = mjCAMERA_FIXED;
  s.camera.fixedcamid = s.camera_id;
  mjv_makeScene(model, &s.scene, model->ngeom + options.max_overlay_geoms + 64);
  s.scene_made = true;
  mjr_makeContext(model, &s.context, mjFONTSCALE_50);
  s.context_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &s.context);
  if (s.context.currentBuffer != mjFB_OFFSCREEN) {
    throw std::runtime_error("HeadCamera: mjr_setBuffer(mjFB_OFFSCREEN) did not take effect");
  }
}

HeadCamera::~HeadCamera() = default;

void HeadCamera::Render(mjData_* data, const DishSurface& surface,
                        const Eigen::Isometry3d& dish_pose,
                        const std::vector<CameraMarker>& markers, RgbImage* image) {
  Impl& s = *impl_;
  const std::lock_guard<std::mutex> lock(GlMutex());
  s.MakeCurrent();
  mjv_updateScene(s.m, data, &s.option, &s.perturb, &s.camera, mjCAT_ALL, &s.scene);
  s.overlays = 0;
  s.truncated = false;
  s.AddSurface(surface, dish_pose);
  s.AddMarkers(markers);
  mjr_setBuffer(mjFB_OFFSCREEN, &s.context);
  const mjrRect viewport = {0, 0, s.o.width, s.o.height};
  mjr_render(viewport, &s.scene, &s.context);
  mjr_readPixels(s.pixels.data(), nullptr, viewport, &s.context);
  const int w = s.o.width, h = s.o.height;
  image->width = w;
  image->height = h;
  image->rgb.resize(static_cast<size_t>(w) * h * 3);
  const size_t row = static_cast<size_t>(w) * 3;
  for (int r = 0; r < h; ++r) {  // MuJoCo reads bottom-up; RgbImage is top row first
    std::copy_n(s.pixels.data() + static_cast<size_t>(h - 1 - r) * row, row,
                image->rgb.data() + static_cast<size_t>(r) * row);
  }
  image->camera = s.Camera(data);
}

int HeadCamera::overlay_geoms() const { return impl_->overlays; }
bool HeadCamera::overlay_truncated() const { return impl_->truncated; }

void AddSensorNoise(double std, core::Rng* rng, RgbImage* image) {
  if (!(std > 0)) return;
  for (uint8_t& v : image->rgb) {
    const long n = std::lround(v + std * rng->Normal());
    v = static_cast<uint8_t>(std::clamp(n, 0L, 255L));
  }
}

}  // namespace assistopt::robot::sim
