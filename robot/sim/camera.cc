#include "robot/sim/camera.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

namespace assistopt::robot::sim {

RgbImage RenderTopView(const DishSurface& surface, int size) {
  const DishSpec& dish = surface.dish();
  const double extent = std::max(dish.depth, dish.width) / 0.85;
  const double px_per_m = size / extent;
  cv::Mat img(size, size, CV_8UC3, cv::Scalar(60, 64, 70));  // sink steel, RGB order
  const int n = surface.grid();
  const Eigen::Vector3d dirt_rgb(0.45, 0.28, 0.1), water_rgb(0.35, 0.55, 0.95);
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) {
      const double x = (c + 0.5 - size / 2.0) / px_per_m;
      const double y = (size / 2.0 - (r + 0.5)) / px_per_m;
      if (!dish.Inside(x, y)) continue;
      const int i = std::clamp(static_cast<int>((x + dish.depth / 2) / dish.depth * n), 0, n - 1);
      const int j = std::clamp(static_cast<int>((y + dish.width / 2) / dish.width * n), 0, n - 1);
      Eigen::Vector3d rgb = dish.color;
      if (surface.Wet(i, j)) rgb = 0.8 * rgb + 0.2 * water_rgb;
      const double d = surface.InOutline(i, j) ? surface.Dirt(i, j) : 0.0;
      rgb = (1 - 0.9 * d) * rgb + 0.9 * d * dirt_rgb;
      img.at<cv::Vec3b>(r, c) =
          cv::Vec3b(static_cast<uchar>(255 * rgb.x()), static_cast<uchar>(255 * rgb.y()),
                    static_cast<uchar>(255 * rgb.z()));
    }
  }
  std::vector<cv::Point> outline;
  for (const Eigen::Vector2d& p : dish.Outline(96)) {
    outline.emplace_back(static_cast<int>(size / 2.0 + p.x() * px_per_m),
                         static_cast<int>(size / 2.0 - p.y() * px_per_m));
  }
  cv::polylines(img, outline, true, cv::Scalar(30, 30, 30), 1, cv::LINE_AA);
  cv::GaussianBlur(img, img, cv::Size(3, 3), 0.6);
  RgbImage out;
  out.width = out.height = size;
  out.rgb.assign(img.data, img.data + static_cast<size_t>(size) * size * 3);
  return out;
}

}  // namespace assistopt::robot::sim
