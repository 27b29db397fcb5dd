// Dirt detection for scrubbing (paper section 4.3, the dirt-detection figure): "The points
// with a large color difference are extracted by using RGB Canny Edge Detection of OpenCV.
// The distribution of the points is clustered inside the edge of the object, and the center
// of gravity of the point group in the largest cluster is used as the dirty target point."
//
// DetectDirt, step by step (all image work at a fixed metric scale, see work_px_per_m):
//  1. Region: the 8 corners of the object's box are projected through image.camera; the
//     crop around their convex hull is resampled so that 1 m on the dish is work_px_per_m
//     pixels (Canny's thresholds then mean the same for any camera and distance).
//  2. Dish mask ("inside the edge of the object"): pixels of the hull whose CIE Lab colour
//     differs from the sink (median of a ring just outside the hull) by > background_delta_e;
//     the largest such component, holes filled (dirt is inside the dish), eroded by
//     rim_margin so the dish's outline edge and the sink never count (the whole hull when
//     that component is under min_dish_fill of it: a dish the colour of the sink).
//  3. Edges: cv::Canny on each of R, G, B (after a Gaussian blur), OR'ed, kept inside the
//     dish mask.
//  4. Colour support (our addition, the paper is silent): an edge point is kept only when a
//     pixel within support_radius of it is "stain-coloured": its Lab chroma moved away from
//     the clean dish's colour by > stain_delta_ab (raised to stain_noise_factor robust
//     sigmas of the dish's a* on noisy, dark dishes; specks < stain_min_size opened away),
//     where a move towards blue (b* down: water tint, sky/steel reflections) does not count,
//     nor does a pixel brighter than the dish and nearly neutral (a specular highlight
//     bleaching a coloured dish), and lightness (shading, shadows, the rim and the bowl
//     walls) is ignored altogether.
//  5. Clusters: the kept edge points are dilated by cluster_gap and labelled with
//     cv::connectedComponentsWithStats; a cluster is the edge points under one component.
//  6. The largest cluster (most edge points) with >= min_cluster_points points gives the
//     dirty pixel (its centroid) and the 3-D point: the pixel's ray meets the dish's upper
//     surface, the plane through box centre + R (0, 0, -height/2 + surface_above_bottom)
//     with normal R z (R: the box orientation).
// A clean dish yields found = false with a reason; the detector never falls back to a guess.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "robot/pr2_driver.h"

namespace assistopt::robot::washing {

struct DirtDetectorOptions {
  // Image scale the detector works at, pixels per metre on the dish (at the box centre's
  // depth); 800 px/m = 1.25 mm per pixel, a 25 cm plate spans 200 px.
  double work_px_per_m = 800;
  // work pixels, Gaussian blur before Canny (noise); at least 0.7 input pixels.
  double blur_sigma = 1.0;
  // cv::Canny hysteresis thresholds on each 8-bit channel (3x3 Sobel, L2 gradient). Low
  // because the colour-support test (below) rejects the weak edges that are not dirt.
  double canny_low = 8;
  double canny_high = 20;
  // Dish mask.
  double background_delta_e = 8;  // CIE76 Delta E from the sink's median colour
  double background_ring = 0.02;  // m, width of the ring outside the box sampled as sink
  double background_gap = 0.005;  // m, gap between the box outline and that ring
  double rim_margin = 0.008;  // m, the dish mask is eroded by this (at most 1/5 of the box width)
  // A segmented dish smaller than this share of the projected box is not trusted: the
  // box's projection is the dish mask instead (a dish the colour of the sink).
  double min_dish_fill = 0.3;
  // Colour support.
  double stain_delta_ab = 8;  // Lab a*b* distance from the dish's median colour
  bool ignore_bluish = true;  // a shift towards blue (b* < dish b*) is not a stain
  // The dish's reference b*: this quantile of the b* of dish pixels whose a* is within
  // stain_delta_ab / 2 of the median a* (0.5: the median; higher: the dry dish when water
  // tints much of it blue).
  double stain_reference_quantile = 0.85;
  // The threshold is at least this many robust sigmas of the dish's a* (noise on dark dishes).
  double stain_noise_factor = 4;
  double stain_min_size = 0.003;  // m, stain-coloured specks narrower than this are noise
  // A pixel brighter than the dish (L*) with |a*b*| below this is a specular highlight.
  double highlight_chroma = 6;
  double support_radius = 0.004;  // m, a stain pixel must lie this close to an edge point
  // Clustering.
  double cluster_gap = 0.005;   // m, edge points closer than about 2x this join a cluster
  int min_cluster_points = 20;  // edge points (work pixels) for a cluster to be dirt
  // Upper surface: box bottom + this along the box z axis (ScrubOptions::floor_thickness).
  double surface_above_bottom = 0.004;  // m

  // False with the name and value of the first bad field.
  bool IsValid(std::string* error) const;
};

// Per-pixel intermediate images at the input image's resolution, row-major, for figures.
struct DirtDebug {
  int width = 0, height = 0;
  std::vector<uint8_t> dish_mask;  // 1 inside the (eroded) dish mask
  std::vector<uint8_t> edges;      // 0 none, 1 Canny edge rejected, 2 edge kept
  std::vector<int> labels;         // 0 none, else the kept edge point's cluster (1..clusters)
  int largest_label = 0;           // label of the chosen cluster, 0 when none
  double work_scale = 0;           // work pixels per input pixel
  int roi_x = 0, roi_y = 0, roi_width = 0, roi_height = 0;  // the crop worked on, input pixels
};

struct DirtDetection {
  bool found = false;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // continuous (u, v) in the input image
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // m, base_footprint, on the upper surface
  int cluster_points = 0;                           // edge points in the chosen cluster
  int clusters = 0;                                 // clusters of kept edge points
  int edge_points = 0;                              // kept edge points (work pixels)
  std::string reason;                               // why not found; empty when found
};

// Throws std::invalid_argument on invalid options, a malformed image (rgb.size() !=
// width * height * 3, an invalid camera, camera size != image size) or a box with a
// non-finite pose or a size that is not > 0, naming the value. A box behind the camera or
// outside the image is not an error: found = false with the reason.
DirtDetection DetectDirt(const RgbImage& image, const ObjectBox& box,
                         const DirtDetectorOptions& options = {}, DirtDebug* debug = nullptr);

// The paper's figure: four panels side by side: the image, the Canny edges (grey: rejected,
// white: kept, blue: dish-mask outline), the clusters (one colour each, the chosen one
// ringed), the image with the dirty point. Written atomically; throws std::runtime_error
// naming the path, std::invalid_argument when debug does not match the image.
void WriteDirtFigure(const RgbImage& image, const DirtDetection& detection, const DirtDebug& debug,
                     const std::string& path);

}  // namespace assistopt::robot::washing
