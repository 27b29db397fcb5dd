#include "robot/washing/figures.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "core/layout.h"

namespace assistopt::robot::washing {
namespace {

void Finish(cairo_surface_t* surface, const std::string& path) {
  std::filesystem::path p(path);
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  const cairo_status_t st = cairo_surface_write_to_png(surface, path.c_str());
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("cannot write PNG '" + path + "': " + cairo_status_to_string(st));
  }
}

void Blit(cairo_surface_t* surface, const RgbImage& img, int x0, int y0) {
  cairo_surface_flush(surface);
  unsigned char* data = cairo_image_surface_get_data(surface);
  const int stride = cairo_image_surface_get_stride(surface);
  const int w = cairo_image_surface_get_width(surface), h = cairo_image_surface_get_height(surface);
  for (int r = 0; r < img.height && y0 + r < h; ++r) {
    for (int c = 0; c < img.width && x0 + c < w; ++c) {
      const uint8_t* px = &img.rgb[3 * (static_cast<size_t>(r) * img.width + c)];
      uint32_t* out = reinterpret_cast<uint32_t*>(data + (y0 + r) * stride) + (x0 + c);
      *out = 0xFF000000u | (uint32_t(px[0]) << 16) | (uint32_t(px[1]) << 8) | px[2];
    }
  }
  cairo_surface_mark_dirty(surface);
}

}  // namespace

void WriteRgbPng(const RgbImage& image, const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, image.width, image.height);
  Blit(s, image, 0, 0);
  Finish(s, path);
}

void WriteFramesPng(const std::vector<RgbImage>& frames, const std::vector<int>& steps,
                    const std::string& path) {
  if (frames.empty()) throw std::invalid_argument("WriteFramesPng: no frames for '" + path + "'");
  const int fw = frames[0].width, fh = frames[0].height, pad = 6, label = 18;
  const int n = static_cast<int>(frames.size());
  cairo_surface_t* s =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, n * (fw + pad) + pad, fh + 2 * pad + label);
  cairo_t* cr = cairo_create(s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  cairo_destroy(cr);
  for (int i = 0; i < n; ++i) Blit(s, frames[i], pad + i * (fw + pad), pad);
  cr = cairo_create(s);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_font_size(cr, 12);
  for (int i = 0; i < n; ++i) {
    const std::string t =
        "step " + std::to_string(i < static_cast<int>(steps.size()) ? steps[i] : i);
    cairo_move_to(cr, pad + i * (fw + pad) + 4, fh + pad + 14);
    cairo_show_text(cr, t.c_str());
  }
  cairo_destroy(cr);
  Finish(s, path);
}

void WriteEffortsPng(const core::Episode& ep, double period, const std::string& title,
                     const std::string& path) {
  const core::Layout layout = core::Layout::Washing();
  const int W = 900, H = 620, left = 60, right = 150, top = 40, gap = 40;
  const int ph = (H - top - gap - 40) / 2, pw = W - left - right;
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, W, H);
  cairo_t* cr = cairo_create(s);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  const int T = ep.length();
  const double tmax = std::max(1, T) * period;
  static const double colors[7][3] = {{0.12, 0.47, 0.71}, {1.0, 0.5, 0.05},  {0.17, 0.63, 0.17},
                                      {0.84, 0.15, 0.16}, {0.58, 0.4, 0.74}, {0.55, 0.34, 0.29},
                                      {0.89, 0.47, 0.76}};
  cairo_set_font_size(cr, 13);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_move_to(cr, left, 22);
  cairo_show_text(cr, title.c_str());
  for (int arm = 0; arm < 2; ++arm) {
    const int y0 = top + arm * (ph + gap);
    double lo = 1e9, hi = -1e9;
    for (int t = 0; t < T; ++t) {
      for (int j = 0; j < 7; ++j) {
        const double v = ep.x(t, layout.s_robot().begin + 7 * arm + j);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    }
    if (!(hi > lo)) {
      lo -= 1;
      hi += 1;
    }
    const double margin = 0.05 * (hi - lo);
    lo -= margin;
    hi += margin;
    auto X = [&](double t) { return left + pw * t / tmax; };
    auto Y = [&](double v) { return y0 + ph * (1 - (v - lo) / (hi - lo)); };
    // Shade p = 1 steps (row t covers ((t-1) period, t period]).
    cairo_set_source_rgba(cr, 1.0, 0.3, 0.3, 0.22);
    for (int t = 0; t < T; ++t) {
      if (ep.x(t, layout.p_index()) > 0.5) {
        cairo_rectangle(cr, X(t * period), y0, X((t + 1) * period) - X(t * period), ph);
        cairo_fill(cr);
      }
    }
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_set_line_width(cr, 1);
    cairo_rectangle(cr, left, y0, pw, ph);
    cairo_stroke(cr);
    cairo_set_font_size(cr, 11);
    for (int k = 0; k <= 4; ++k) {
      const double v = lo + (hi - lo) * k / 4;
      char buf[32];
      std::snprintf(buf, sizeof(buf), "%.1f", v);
      cairo_move_to(cr, 8, Y(v) + 4);
      cairo_show_text(cr, buf);
      const double tt = tmax * k / 4;
      std::snprintf(buf, sizeof(buf), "%.0f s", tt);
      cairo_move_to(cr, X(tt) - 10, y0 + ph + 14);
      cairo_show_text(cr, buf);
    }
    cairo_move_to(cr, left + 4, y0 + 14);
    cairo_show_text(cr, arm == 0 ? "right arm effort [N m]" : "left arm effort [N m]");
    for (int j = 0; j < 7; ++j) {
      cairo_set_source_rgb(cr, colors[j][0], colors[j][1], colors[j][2]);
      cairo_set_line_width(cr, 1.4);
      for (int t = 0; t < T; ++t) {
        const double v = ep.x(t, layout.s_robot().begin + 7 * arm + j);
        if (t == 0)
          cairo_move_to(cr, X((t + 1) * period), Y(v));
        else
          cairo_line_to(cr, X((t + 1) * period), Y(v));
      }
      cairo_stroke(cr);
      cairo_move_to(cr, left + pw + 10, y0 + 14 + 16 * j);
      const std::string name = layout.names()[layout.s_robot().begin + 7 * arm + j];
      cairo_show_text(cr, name.c_str());
    }
    cairo_set_source_rgba(cr, 1.0, 0.3, 0.3, 0.5);
    cairo_rectangle(cr, left + pw + 10, y0 + 14 + 16 * 7, 12, 10);
    cairo_fill(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, left + pw + 26, y0 + 24 + 16 * 7);
    cairo_show_text(cr, "person pushes");
  }
  cairo_destroy(cr);
  Finish(s, path);
}

}  // namespace assistopt::robot::washing
