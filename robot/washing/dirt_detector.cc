#include "robot/washing/dirt_detector.h"

#include <cairo.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/message.h"

namespace assistopt::robot::washing {
namespace {

// The crop of the input image the detector works on, and its resampling.
struct Region {
  cv::Rect crop;          // input pixels
  double sx = 1, sy = 1;  // work pixels per input pixel
  cv::Mat hull;           // CV_8U work-size mask of the projected box
  double px_per_m = 0;    // work pixels per metre (options.work_px_per_m)
  double rim_margin = 0;  // m, options.rim_margin, at most a fifth of a narrow object's width
  Eigen::Vector3d plane_point, plane_normal;
};

// Work pixel index (x, y) -> continuous input pixel (u, v).
Eigen::Vector2d ToInput(const Region& r, double x, double y) {
  return {(x + 0.5) / r.sx + r.crop.x, (y + 0.5) / r.sy + r.crop.y};
}

cv::Mat Disk(double radius_px) {
  const int r = std::max(0, static_cast<int>(std::lround(radius_px)));
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
}

void ValidateInputs(const RgbImage& image, const ObjectBox& box,
                    const DirtDetectorOptions& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("DirtDetectorOptions: " + error);
  if (image.width <= 0 || image.height <= 0) {
    throw std::invalid_argument("DetectDirt: image size " + core::NumberText(image.width) + " x " +
                                core::NumberText(image.height) + " must be positive");
  }
  const size_t expected = static_cast<size_t>(image.width) * image.height * 3;
  if (image.rgb.size() != expected) {
    throw std::invalid_argument(
        "DetectDirt: image rgb.size() = " + core::NumberText(image.rgb.size()) +
        " != width * height * 3 = " + core::NumberText(expected));
  }
  if (!image.camera.IsValid(&error)) throw std::invalid_argument("DetectDirt: " + error);
  const CameraIntrinsics& k = image.camera.intrinsics;
  if (k.width != image.width || k.height != image.height) {
    throw std::invalid_argument("DetectDirt: camera size " + core::NumberText(k.width) + " x " +
                                core::NumberText(k.height) + " != image size " +
                                core::NumberText(image.width) + " x " +
                                core::NumberText(image.height));
  }
  if (!box.position.allFinite() || !box.orientation.coeffs().allFinite() ||
      box.orientation.norm() < 1e-6) {
    throw std::invalid_argument("DetectDirt: box pose is not finite (or the quaternion is 0)");
  }
  if (!box.size.allFinite() || !(box.size.minCoeff() > 0)) {
    throw std::invalid_argument("DetectDirt: box size (" + core::NumberText(box.size.x()) + ", " +
                                core::NumberText(box.size.y()) + ", " +
                                core::NumberText(box.size.z()) + ") must be finite and > 0");
  }
}

// Projects the box, picks the crop and the work scale; false (and a reason) when the box
// is behind the camera or outside the image.
constexpr double kMaxDepth = 5.0;     // m: farther boxes are not on the table
constexpr double kMaxUpsample = 8.0;  // work pixels per input pixel, at most

bool MakeRegion(const RgbImage& image, const ObjectBox& box, const DirtDetectorOptions& o,
                Region* r, std::string* reason) {
  const Eigen::Matrix3d rot = box.orientation.normalized().toRotationMatrix();
  const Eigen::Vector3d half = box.size / 2;
  std::vector<cv::Point2f> corners;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d local((i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(),
                                (i & 4 ? 1 : -1) * half.z());
    Eigen::Vector2d px;
    if (!image.camera.Project(box.position + rot * local, &px)) {
      *reason = "the box is not in front of the camera";
      return false;
    }
    corners.emplace_back(static_cast<float>(px.x()), static_cast<float>(px.y()));
  }
  const CameraIntrinsics& k = image.camera.intrinsics;
  const double depth = (image.camera.pose.inverse() * box.position).z();
  if (!(depth <= kMaxDepth)) {
    // A dish that fell out of the scene (the simulator's dropped dish keeps falling): a far
    // box would ask for a work image of its metres at work_px_per_m from a few pixels.
    *reason = "the box is " + core::NumberText(depth) + " m from the camera (more than " +
              core::NumberText(kMaxDepth) + " m: not on the table)";
    return false;
  }
  const double input_px_per_m = 0.5 * (k.fx + k.fy) / depth;
  // Cap the work image so a huge box (or a camera pressed against it) stays cheap.
  const double extent = std::max(box.size.x(), box.size.y()) + 2 * o.background_ring;
  const double px_per_m = std::min(o.work_px_per_m, 1500.0 / extent);
  // Upsampling the input more than kMaxUpsample times adds no information, only memory.
  const double scale = std::min(px_per_m / input_px_per_m, kMaxUpsample);

  const cv::Rect2f bounds = cv::boundingRect(corners);
  const float pad = static_cast<float>((o.background_gap + o.background_ring) * input_px_per_m + 2);
  const cv::Rect wanted(static_cast<int>(std::floor(bounds.x - pad)),
                        static_cast<int>(std::floor(bounds.y - pad)),
                        static_cast<int>(std::ceil(bounds.width + 2 * pad)),
                        static_cast<int>(std::ceil(bounds.height + 2 * pad)));
  r->crop = wanted & cv::Rect(0, 0, image.width, image.height);
  if (r->crop.width < 4 || r->crop.height < 4) {
    *reason = "the box is outside the image";
    return false;
  }
  const cv::Size work(std::max(8, static_cast<int>(std::lround(r->crop.width * scale))),
                      std::max(8, static_cast<int>(std::lround(r->crop.height * scale))));
  r->sx = static_cast<double>(work.width) / r->crop.width;
  r->sy = static_cast<double>(work.height) / r->crop.height;
  r->px_per_m = px_per_m;
  r->rim_margin = std::min(o.rim_margin, 0.2 * std::min(box.size.x(), box.size.y()));

  // Hull in work pixel-index coordinates, 4 fractional bits for fillConvexPoly.
  std::vector<cv::Point2f> hull_f;
  cv::convexHull(corners, hull_f);
  std::vector<cv::Point> hull;
  for (const cv::Point2f& p : hull_f) {
    hull.emplace_back(static_cast<int>(std::lround(16 * ((p.x - r->crop.x) * r->sx - 0.5))),
                      static_cast<int>(std::lround(16 * ((p.y - r->crop.y) * r->sy - 0.5))));
  }
  r->hull = cv::Mat::zeros(work, CV_8U);
  cv::fillConvexPoly(r->hull, hull, cv::Scalar(255), cv::LINE_8, 4);
  if (cv::countNonZero(r->hull) < 16) {
    *reason = "the box is outside the image";
    return false;
  }
  r->plane_normal = rot.col(2);
  r->plane_point = box.position + rot * Eigen::Vector3d(0, 0, -half.z() + o.surface_above_bottom);
  return true;
}

// Median of one float channel under a mask.
double MaskedMedian(const cv::Mat& channel, const cv::Mat& mask) {
  std::vector<float> v;
  for (int y = 0; y < channel.rows; ++y) {
    const float* c = channel.ptr<float>(y);
    const uint8_t* m = mask.ptr<uint8_t>(y);
    for (int x = 0; x < channel.cols; ++x) {
      if (m[x]) v.push_back(c[x]);
    }
  }
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// The dish inside the box hull: what differs from the sink, largest component, holes
// filled, eroded by rim_margin; the hull itself when nothing in it differs from the sink.
cv::Mat DishMask(const cv::Mat& lab, const Region& r, const DirtDetectorOptions& o) {
  cv::Mat near, far;
  cv::dilate(r.hull, near, Disk(o.background_gap * r.px_per_m));
  cv::dilate(r.hull, far, Disk((o.background_gap + o.background_ring) * r.px_per_m));
  const cv::Mat ring = far & ~near;
  cv::Mat fg;
  if (cv::countNonZero(ring) < 30) {
    fg = r.hull.clone();  // the box fills the image: no sink to compare with
  } else {
    std::vector<cv::Mat> ch;
    cv::split(lab, ch);
    const cv::Scalar sink(MaskedMedian(ch[0], ring), MaskedMedian(ch[1], ring),
                          MaskedMedian(ch[2], ring));
    cv::Mat diff, dist;
    cv::absdiff(lab, sink, diff);
    diff = diff.mul(diff);
    cv::transform(diff, dist, cv::Matx13f(1, 1, 1));
    fg = (dist > o.background_delta_e * o.background_delta_e) & r.hull;
    cv::morphologyEx(fg, fg, cv::MORPH_OPEN, Disk(1));
    cv::morphologyEx(fg, fg, cv::MORPH_CLOSE, Disk(2));
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(fg, labels, stats, centroids, 8);
  int best = 0;
  for (int i = 1; i < n; ++i) {
    if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA))
      best = i;
  }
  cv::Mat dish = cv::Mat::zeros(fg.size(), CV_8U);
  if (best > 0) {
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(labels == best, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(dish, contours, -1, cv::Scalar(255), cv::FILLED);
    dish &= r.hull;
  }
  // Every object of the table fills over 40% of its box's outline. Less means the dish
  // looks like the sink (a dark bowl in a dark basin) and only a shadow or a stain was
  // segmented: the box's hull stands in; the colour support still rejects the sink and the
  // dish's outline (no hue change).
  if (cv::countNonZero(dish) < o.min_dish_fill * cv::countNonZero(r.hull)) dish = r.hull.clone();
  cv::erode(dish, dish, Disk(r.rim_margin * r.px_per_m));
  return dish;
}

// Pixels of the dish whose chroma moved away from the dish's own colour, dilated by
// support_radius: where an edge point may be dirt.
cv::Mat StainSupport(const cv::Mat& lab, const cv::Mat& dish, const Region& r,
                     const DirtDetectorOptions& o) {
  std::vector<cv::Mat> ch;
  cv::split(lab, ch);
  // The clean dish's colour. Water tint only lowers b* and dirt raises a* (and b*), so: a*
  // from the median, b* from the upper part (stain_reference_quantile) of the pixels whose
  // a* is near that median, i.e. the dry clean dish even when most of it is wet.
  const double a0 = MaskedMedian(ch[1], dish);
  std::vector<float> bs;
  for (int y = 0; y < dish.rows; ++y) {
    const uint8_t* m = dish.ptr<uint8_t>(y);
    const float* pa = ch[1].ptr<float>(y);
    const float* pb = ch[2].ptr<float>(y);
    for (int x = 0; x < dish.cols; ++x) {
      if (m[x] && std::abs(pa[x] - a0) < 0.5 * o.stain_delta_ab) bs.push_back(pb[x]);
    }
  }
  double b0 = MaskedMedian(ch[2], dish);
  if (!bs.empty()) {
    const size_t k = std::min(bs.size() - 1, static_cast<size_t>(o.stain_reference_quantile *
                                                                 static_cast<double>(bs.size())));
    std::nth_element(bs.begin(), bs.begin() + k, bs.end());
    b0 = bs[k];
  }
  cv::Mat da = ch[1] - a0, db = ch[2] - b0;
  if (o.ignore_bluish) db = cv::max(db, 0.0);
  cv::Mat score;
  cv::magnitude(da, db, score);
  // Sensor noise makes the chroma of dark dishes flicker: the threshold rises to
  // stain_noise_factor robust sigmas (1.4826 MAD) of the dish's a*, and specks smaller than
  // stain_min_size are opened away (a stain to scrub is centimetres across).
  cv::Mat dev = cv::abs(ch[1] - a0);
  const double sigma = 1.4826 * MaskedMedian(dev, dish);
  const double threshold = std::max(o.stain_delta_ab, o.stain_noise_factor * sigma);
  cv::Mat stain = (score > threshold) & dish;
  // Specular highlights bleach any dish towards white: brighter than the dish and nearly
  // neutral is never a stain (dirt on a dark dish is brighter too, but it has a hue).
  cv::Mat chroma;
  cv::magnitude(ch[1], ch[2], chroma);
  const double l0 = MaskedMedian(ch[0], dish);
  stain &= ~((ch[0] > l0) & (chroma < o.highlight_chroma));
  cv::morphologyEx(stain, stain, cv::MORPH_OPEN, Disk(0.5 * o.stain_min_size * r.px_per_m));
  cv::dilate(stain, stain, Disk(o.support_radius * r.px_per_m));
  return stain;
}

// cv::Canny on each of R, G, B, OR'ed.
cv::Mat RgbCanny(const cv::Mat& blurred, const DirtDetectorOptions& o) {
  std::vector<cv::Mat> ch;
  cv::split(blurred, ch);
  cv::Mat edges = cv::Mat::zeros(blurred.size(), CV_8U), e;
  for (const cv::Mat& c : ch) {
    cv::Canny(c, e, o.canny_low, o.canny_high, 3, true);
    edges |= e;
  }
  return edges;
}

struct Clusters {
  cv::Mat labels;  // CV_32S, the component of each work pixel
  std::vector<int> count;
  std::vector<double> sum_x, sum_y;
  int best = 0, clusters = 0, points = 0;
};

// Edge points joined by cv::connectedComponents on the edges dilated by cluster_gap.
Clusters Cluster(const cv::Mat& kept, const Region& r, const DirtDetectorOptions& o) {
  Clusters c;
  cv::Mat grown, stats, centroids;
  cv::dilate(kept, grown, Disk(o.cluster_gap * r.px_per_m));
  const int n = cv::connectedComponentsWithStats(grown, c.labels, stats, centroids, 8);
  c.count.assign(n, 0);
  c.sum_x.assign(n, 0);
  c.sum_y.assign(n, 0);
  for (int y = 0; y < kept.rows; ++y) {
    const uint8_t* k = kept.ptr<uint8_t>(y);
    const int* l = c.labels.ptr<int>(y);
    for (int x = 0; x < kept.cols; ++x) {
      if (!k[x]) continue;
      ++c.count[l[x]];
      c.sum_x[l[x]] += x;
      c.sum_y[l[x]] += y;
      ++c.points;
    }
  }
  for (int i = 1; i < n; ++i) {
    if (c.count[i] > 0) ++c.clusters;
    if (c.count[i] > c.count[c.best]) c.best = i;
  }
  return c;
}

void FillDebug(const RgbImage& image, const Region& r, const cv::Mat& dish, const cv::Mat& edges,
               const cv::Mat& kept, const Clusters& c, DirtDebug* d) {
  d->width = image.width;
  d->height = image.height;
  const size_t n = static_cast<size_t>(image.width) * image.height;
  d->dish_mask.assign(n, 0);
  d->edges.assign(n, 0);
  d->labels.assign(n, 0);
  d->largest_label = c.best;
  d->work_scale = 0.5 * (r.sx + r.sy);
  d->roi_x = r.crop.x;
  d->roi_y = r.crop.y;
  d->roi_width = r.crop.width;
  d->roi_height = r.crop.height;
  // Dish mask: nearest work pixel of each input pixel.
  for (int v = r.crop.y; v < r.crop.y + r.crop.height; ++v) {
    for (int u = r.crop.x; u < r.crop.x + r.crop.width; ++u) {
      const int x = std::min(dish.cols - 1, static_cast<int>((u - r.crop.x + 0.5) * r.sx));
      const int y = std::min(dish.rows - 1, static_cast<int>((v - r.crop.y + 0.5) * r.sy));
      d->dish_mask[static_cast<size_t>(v) * image.width + u] = dish.at<uint8_t>(y, x) ? 1 : 0;
    }
  }
  // Edges and labels: each work pixel marks the input pixel it falls in (thin lines stay).
  for (int y = 0; y < edges.rows; ++y) {
    for (int x = 0; x < edges.cols; ++x) {
      if (!edges.at<uint8_t>(y, x) && !kept.at<uint8_t>(y, x)) continue;
      const Eigen::Vector2d p = ToInput(r, x, y);
      const int u = std::clamp(static_cast<int>(p.x()), 0, image.width - 1);
      const int v = std::clamp(static_cast<int>(p.y()), 0, image.height - 1);
      const size_t i = static_cast<size_t>(v) * image.width + u;
      if (kept.at<uint8_t>(y, x)) {
        d->edges[i] = 2;
        d->labels[i] = c.labels.at<int>(y, x);
      } else if (d->edges[i] == 0) {
        d->edges[i] = 1;
      }
    }
  }
}

}  // namespace

bool DirtDetectorOptions::IsValid(std::string* error) const {
  auto fail = [&](const std::string& name, double v, const std::string& rule) {
    if (error) *error = name + " = " + core::NumberText(v) + " " + rule;
    return false;
  };
  auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(work_px_per_m) && work_px_per_m >= 100 && work_px_per_m <= 5000))
    return fail("work_px_per_m", work_px_per_m, "is outside [100, 5000]");
  if (!(finite(blur_sigma) && blur_sigma >= 0 && blur_sigma <= 10))
    return fail("blur_sigma", blur_sigma, "is outside [0, 10]");
  if (!(finite(canny_low) && canny_low > 0)) return fail("canny_low", canny_low, "must be > 0");
  if (!(finite(canny_high) && canny_high >= canny_low))
    return fail("canny_high", canny_high, "must be >= canny_low");
  if (!(finite(background_delta_e) && background_delta_e >= 0))
    return fail("background_delta_e", background_delta_e, "must be >= 0");
  if (!(finite(background_ring) && background_ring > 0 && background_ring <= 0.2))
    return fail("background_ring", background_ring, "is outside (0, 0.2] m");
  if (!(finite(background_gap) && background_gap >= 0 && background_gap <= 0.1))
    return fail("background_gap", background_gap, "is outside [0, 0.1] m");
  if (!(finite(rim_margin) && rim_margin >= 0 && rim_margin <= 0.1))
    return fail("rim_margin", rim_margin, "is outside [0, 0.1] m");
  if (!(finite(min_dish_fill) && min_dish_fill >= 0 && min_dish_fill <= 1))
    return fail("min_dish_fill", min_dish_fill, "is outside [0, 1]");
  if (!(finite(stain_delta_ab) && stain_delta_ab >= 0))
    return fail("stain_delta_ab", stain_delta_ab, "must be >= 0");
  if (!(finite(stain_reference_quantile) && stain_reference_quantile >= 0 &&
        stain_reference_quantile <= 1))
    return fail("stain_reference_quantile", stain_reference_quantile, "is outside [0, 1]");
  if (!(finite(highlight_chroma) && highlight_chroma >= 0))
    return fail("highlight_chroma", highlight_chroma, "must be >= 0");
  if (!(finite(stain_noise_factor) && stain_noise_factor >= 0))
    return fail("stain_noise_factor", stain_noise_factor, "must be >= 0");
  if (!(finite(stain_min_size) && stain_min_size >= 0 && stain_min_size <= 0.05))
    return fail("stain_min_size", stain_min_size, "is outside [0, 0.05] m");
  if (!(finite(support_radius) && support_radius >= 0 && support_radius <= 0.05))
    return fail("support_radius", support_radius, "is outside [0, 0.05] m");
  if (!(finite(cluster_gap) && cluster_gap >= 0 && cluster_gap <= 0.05))
    return fail("cluster_gap", cluster_gap, "is outside [0, 0.05] m");
  if (min_cluster_points < 1) return fail("min_cluster_points", min_cluster_points, "must be >= 1");
  if (!finite(surface_above_bottom))
    return fail("surface_above_bottom", surface_above_bottom, "must be finite");
  return true;
}

DirtDetection DetectDirt(const RgbImage& image, const ObjectBox& box,
                         const DirtDetectorOptions& options, DirtDebug* debug) {
  ValidateInputs(image, box, options);
  DirtDetection out;
  if (debug) *debug = DirtDebug{};
  Region region;
  if (!MakeRegion(image, box, options, &region, &out.reason)) return out;

  const cv::Mat full(image.height, image.width, CV_8UC3, const_cast<uint8_t*>(image.rgb.data()));
  cv::Mat work, blurred, lab;
  cv::resize(full(region.crop), work, region.hull.size(), 0, 0,
             region.sx < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  // Noise lives on input pixels: when the crop is enlarged, blur at least 0.7 of one.
  const double sigma = std::max(options.blur_sigma, 0.7 * std::max(region.sx, region.sy));
  if (options.blur_sigma > 0) {
    cv::GaussianBlur(work, blurred, cv::Size(0, 0), sigma);
  } else {
    blurred = work;
  }
  blurred.convertTo(lab, CV_32F, 1.0 / 255);
  cv::cvtColor(lab, lab, cv::COLOR_RGB2Lab);

  const cv::Mat dish = DishMask(lab, region, options);
  const cv::Mat edges = RgbCanny(blurred, options);
  cv::Mat kept = cv::Mat::zeros(edges.size(), CV_8U);
  if (cv::countNonZero(dish) > 0) kept = edges & dish & StainSupport(lab, dish, region, options);
  const Clusters c = Cluster(kept, region, options);
  if (debug) FillDebug(image, region, dish, edges, kept, c, debug);

  out.clusters = c.clusters;
  out.edge_points = c.points;
  if (cv::countNonZero(dish) == 0) {
    out.reason = "the dish mask is empty after eroding it by rim_margin";
    return out;
  }
  if (c.best == 0) {
    out.reason = "no stain-coloured edge points inside the dish";
    return out;
  }
  out.cluster_points = c.count[c.best];
  if (out.cluster_points < options.min_cluster_points) {
    out.reason = "largest cluster has " + core::NumberText(out.cluster_points) + " edge points < " +
                 core::NumberText(options.min_cluster_points) + " (min_cluster_points)";
    return out;
  }
  out.pixel =
      ToInput(region, c.sum_x[c.best] / out.cluster_points, c.sum_y[c.best] / out.cluster_points);
  if (!image.camera.IntersectPlane(out.pixel, region.plane_point, region.plane_normal,
                                   &out.point)) {
    out.reason = "the dirty pixel's ray does not meet the dish's upper surface";
    return out;
  }
  out.found = true;
  return out;
}

namespace {

// One panel: RGB pixels (row-major) -> a cairo surface.
cairo_surface_t* PanelSurface(int w, int h, const std::vector<uint8_t>& rgb) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, w, h);
  cairo_surface_flush(s);
  unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < h; ++y) {
    uint32_t* row = reinterpret_cast<uint32_t*>(data + y * stride);
    for (int x = 0; x < w; ++x) {
      const uint8_t* p = &rgb[3 * (static_cast<size_t>(y) * w + x)];
      row[x] = 0xFF000000u | (uint32_t(p[0]) << 16) | (uint32_t(p[1]) << 8) | p[2];
    }
  }
  cairo_surface_mark_dirty(s);
  return s;
}

// Distinct, saturated colours for cluster labels.
void LabelColour(int label, uint8_t* rgb) {
  const double h = std::fmod(label * 0.618034, 1.0) * 6;
  const int i = static_cast<int>(h);
  const double f = h - i;
  const double v[6][3] = {{1, f, 0},     {1 - f, 1, 0}, {0, 1, f},
                          {0, 1 - f, 1}, {f, 0, 1},     {1, 0, 1 - f}};
  for (int k = 0; k < 3; ++k) rgb[k] = static_cast<uint8_t>(40 + 215 * v[i % 6][k]);
}

cairo_status_t AppendPng(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

void WriteDirtFigure(const RgbImage& image, const DirtDetection& detection, const DirtDebug& debug,
                     const std::string& path) {
  const int w = image.width, h = image.height;
  const size_t n = static_cast<size_t>(w) * h;
  if (w <= 0 || h <= 0 || image.rgb.size() != 3 * n || debug.width != w || debug.height != h ||
      debug.edges.size() != n || debug.labels.size() != n || debug.dish_mask.size() != n) {
    throw std::invalid_argument("WriteDirtFigure: debug images do not match the " +
                                core::NumberText(w) + " x " + core::NumberText(h) + " image for '" +
                                path + "'");
  }
  std::vector<uint8_t> edges(3 * n, 0), clusters(3 * n, 0);
  for (size_t i = 0; i < n; ++i) {
    // Outline of the dish mask: a mask pixel with a 4-neighbour outside it.
    const size_t x = i % w, sw = w;
    const bool rim = debug.dish_mask[i] && (x == 0 || x + 1 == sw || i < sw || i + sw >= n ||
                                            !debug.dish_mask[i - 1] || !debug.dish_mask[i + 1] ||
                                            !debug.dish_mask[i - sw] || !debug.dish_mask[i + sw]);
    uint8_t* e = &edges[3 * i];
    if (debug.edges[i] == 2) {
      e[0] = e[1] = e[2] = 255;
    } else if (debug.edges[i] == 1) {
      e[0] = e[1] = e[2] = 100;
    } else if (rim) {
      e[0] = 40, e[1] = 90, e[2] = 255;
    }
    uint8_t* c = &clusters[3 * i];
    if (debug.labels[i] > 0) {
      LabelColour(debug.labels[i], c);
    } else if (debug.dish_mask[i]) {
      c[0] = c[1] = c[2] = 35;
    }
  }
  // Panels show the crop the detector worked on (the whole image when it had none),
  // scaled to about 280 pixels high.
  cv::Rect roi(debug.roi_x, debug.roi_y, debug.roi_width, debug.roi_height);
  roi &= cv::Rect(0, 0, w, h);
  if (roi.area() == 0) roi = cv::Rect(0, 0, w, h);
  const double zoom = std::clamp(280.0 / roi.height, 0.25, 8.0);
  const int pad = 8, label = 20;
  const int pw = static_cast<int>(std::ceil(roi.width * zoom));
  const int ph = static_cast<int>(std::ceil(roi.height * zoom));
  cairo_surface_t* fig =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, 4 * pw + 5 * pad, ph + 2 * pad + label);
  cairo_t* cr = cairo_create(fig);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const std::vector<uint8_t>* panels[4] = {&image.rgb, &edges, &clusters, &image.rgb};
  const char* titles[4] = {"image", "RGB Canny edges", "clusters", "dirty point"};
  for (int k = 0; k < 4; ++k) {
    cairo_surface_t* p = PanelSurface(w, h, *panels[k]);
    cairo_save(cr);
    cairo_rectangle(cr, pad + k * (pw + pad), pad, pw, ph);
    cairo_clip(cr);
    cairo_translate(cr, pad + k * (pw + pad), pad);
    cairo_scale(cr, zoom, zoom);
    cairo_set_source_surface(cr, p, -roi.x, -roi.y);
    cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
    cairo_paint(cr);
    cairo_restore(cr);
    cairo_surface_destroy(p);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_font_size(cr, 12);
    cairo_move_to(cr, pad + k * (pw + pad) + 2, ph + pad + 15);
    cairo_show_text(cr, titles[k]);
  }
  const double x0 = pad + 3 * (pw + pad), y0 = pad;
  cairo_new_path(cr);
  if (detection.found) {
    const double u = x0 + zoom * (detection.pixel.x() - roi.x);
    const double v = y0 + zoom * (detection.pixel.y() - roi.y);
    cairo_set_source_rgb(cr, 1, 0.1, 0.1);
    cairo_set_line_width(cr, 2);
    cairo_arc(cr, u, v, 8, 0, 2 * M_PI);
    cairo_move_to(cr, u - 12, v);
    cairo_line_to(cr, u + 12, v);
    cairo_move_to(cr, u, v - 12);
    cairo_line_to(cr, u, v + 12);
    cairo_stroke(cr);
  } else {
    cairo_set_source_rgb(cr, 1, 1, 0.2);
    cairo_set_font_size(cr, 12);
    cairo_move_to(cr, x0 + 4, y0 + 16);
    cairo_show_text(cr, "no dirt");
    cairo_set_font_size(cr, 9);  // the reason, in the label row under the panel
    cairo_set_source_rgb(cr, 0.6, 0, 0);
    cairo_move_to(cr, x0 + 80, ph + pad + 15);
    cairo_show_text(cr, detection.reason.c_str());
  }
  cairo_destroy(cr);
  std::string png;
  const cairo_status_t st = cairo_surface_write_to_png_stream(fig, AppendPng, &png);
  cairo_surface_destroy(fig);
  if (st != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("cannot encode PNG '" + path + "': " + cairo_status_to_string(st));
  }
  core::WriteFileAtomically(path, png);
}

}  // namespace assistopt::robot::washing
