#include "toy2d/plot.h"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"

namespace assistopt::toy2d {

namespace {

const Rgb kRed{0.85, 0.1, 0.1};
const Rgb kGreen{0.1, 0.6, 0.2};
const Rgb kBlue{0.15, 0.3, 0.85};
const Rgb kGrey{0.4, 0.4, 0.4};

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

void SavePng(cairo_surface_t* surface, const std::string& path) {
  std::string png;
  const cairo_status_t status = cairo_surface_write_to_png_stream(surface, AppendToString, &png);
  cairo_surface_destroy(surface);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("toy2d plot: cairo could not encode " + path + ": " +
                             cairo_status_to_string(status));
  }
  core::WriteFileAtomically(path, png);
}

void SetColor(cairo_t* cr, const Rgb& c, double alpha = 1.0) {
  cairo_set_source_rgba(cr, c.r, c.g, c.b, alpha);
}

void Text(cairo_t* cr, double x, double y, const std::string& text, double size, double align = 0.0,
          bool bold = false) {
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  cairo_move_to(cr, x - align * extents.x_advance, y);
  cairo_show_text(cr, text.c_str());
}

std::string Format(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.3g", v);
  return buffer;
}

cairo_surface_t* NewSurface(int width, int height, cairo_t** cr) {
  if (width <= 0 || height <= 0 || width > 20000 || height > 20000) {
    throw std::invalid_argument("toy2d plot: bad image size");
  }
  cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width, height);
  *cr = cairo_create(surface);
  cairo_set_source_rgb(*cr, 1, 1, 1);
  cairo_paint(*cr);
  return surface;
}

void DrawLinePanel(cairo_t* cr, const LinePanel& panel, double x0, double y0, double w, double h) {
  const double left = x0 + 58, right = x0 + w - 12, top = y0 + 30, bottom = y0 + h - 38;
  auto ty = [&](double v) { return panel.log_y ? (v > 0 ? std::log10(v) : NAN) : v; };
  double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
  for (const Series& s : panel.series) {
    for (size_t i = 0; i < s.y.size(); ++i) {
      const double x = s.x.empty() ? double(i) : s.x[i], y = ty(s.y[i]);
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      xmin = std::min(xmin, x), xmax = std::max(xmax, x);
      ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    }
  }
  if (std::isfinite(panel.y_min) && std::isfinite(panel.y_max)) {
    ymin = ty(panel.y_min), ymax = ty(panel.y_max);
  }
  if (!(xmin <= xmax)) xmin = 0, xmax = 1;
  if (!(ymin <= ymax) || !std::isfinite(ymin) || !std::isfinite(ymax)) ymin = 0, ymax = 1;
  if (xmax - xmin < 1e-12) xmin -= 0.5, xmax += 0.5;
  if (ymax - ymin < 1e-12) ymin -= 0.5, ymax += 0.5;
  const double pad = 0.04 * (ymax - ymin);
  ymin -= pad, ymax += pad;
  auto px = [&](double x) { return left + (x - xmin) / (xmax - xmin) * (right - left); };
  auto py = [&](double y) { return bottom - (y - ymin) / (ymax - ymin) * (bottom - top); };

  SetColor(cr, {0, 0, 0});
  Text(cr, 0.5 * (left + right), y0 + 18, panel.title, 13, 0.5, true);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_stroke(cr);
  for (int i = 0; i <= 4; ++i) {
    const double fx = xmin + i * (xmax - xmin) / 4, fy = ymin + i * (ymax - ymin) / 4;
    SetColor(cr, {0.9, 0.9, 0.9});
    cairo_move_to(cr, left, py(fy));
    cairo_line_to(cr, right, py(fy));
    cairo_stroke(cr);
    SetColor(cr, {0, 0, 0});
    Text(cr, px(fx), bottom + 14, Format(fx), 10, 0.5);
    Text(cr, left - 4, py(fy) + 4, panel.log_y ? Format(std::pow(10.0, fy)) : Format(fy), 10, 1.0);
  }
  Text(cr, 0.5 * (left + right), y0 + h - 8, panel.x_label, 11, 0.5);
  cairo_save(cr);
  cairo_translate(cr, x0 + 16, 0.5 * (top + bottom));
  cairo_rotate(cr, -M_PI / 2);
  Text(cr, 0, 0, panel.y_label, 11, 0.5);
  cairo_restore(cr);

  cairo_save(cr);
  cairo_rectangle(cr, left, top, right - left, bottom - top);
  cairo_clip(cr);
  for (const Series& s : panel.series) {
    SetColor(cr, s.color);
    cairo_set_line_width(cr, s.width);
    const double dash[] = {5.0, 3.0};
    cairo_set_dash(cr, dash, s.dashed ? 2 : 0, 0);
    bool pen = false;
    for (size_t i = 0; i < s.y.size(); ++i) {
      const double x = s.x.empty() ? double(i) : s.x[i], y = ty(s.y[i]);
      if (!std::isfinite(x) || !std::isfinite(y)) {
        pen = false;
        continue;
      }
      if (pen)
        cairo_line_to(cr, px(x), py(y));
      else
        cairo_move_to(cr, px(x), py(y));
      pen = true;
    }
    if (s.y.size() == 1 && pen) cairo_line_to(cr, px(s.x.empty() ? 0 : s.x[0]) + 1, py(ty(s.y[0])));
    cairo_stroke(cr);
  }
  cairo_set_dash(cr, nullptr, 0, 0);
  cairo_restore(cr);
  double ly = top + 14;
  for (const Series& s : panel.series) {
    if (s.label.empty()) continue;
    SetColor(cr, s.color);
    cairo_set_line_width(cr, 2.0);
    cairo_move_to(cr, right - 110, ly - 4);
    cairo_line_to(cr, right - 92, ly - 4);
    cairo_stroke(cr);
    SetColor(cr, {0, 0, 0});
    Text(cr, right - 88, ly, s.label, 10);
    ly += 14;
  }
}

void DrawTrajectoryPanel(cairo_t* cr, const GameConfig& config, const TrajectoryPanel& panel,
                         double x0, double y0, double size) {
  const double margin = 10, top = y0 + 40;
  const double side = std::min(size - 2 * margin, size - 40 - margin);
  const double left = x0 + 0.5 * (size - side);
  const double scale = side / config.arena_size;
  auto px = [&](const Eigen::Vector2d& p) { return left + p.x() * scale; };
  auto py = [&](const Eigen::Vector2d& p) { return top + p.y() * scale; };  // y down: paper view
  const EpisodeResult& e = panel.episode;

  SetColor(cr, {0, 0, 0});
  Text(cr, x0 + 0.5 * size, y0 + 16, panel.title, 13, 0.5, true);
  std::ostringstream sub;
  sub << "seed " << e.seed << ": " << e.outcome() << ", " << e.steps << " steps";
  if (e.human_steps > 0) sub << ", p=1 on " << e.human_steps;
  Text(cr, x0 + 0.5 * size, y0 + 32, sub.str(), 10, 0.5);

  SetColor(cr, {0.97, 0.97, 0.97});
  cairo_rectangle(cr, left, top, side, side);
  cairo_fill_preserve(cr);
  SetColor(cr, kGrey);
  cairo_set_line_width(cr, 1.0);
  cairo_stroke(cr);

  cairo_save(cr);
  cairo_rectangle(cr, left, top, side, side);
  cairo_clip(cr);
  // Goal and start.
  SetColor(cr, kBlue, 0.25);
  cairo_arc(cr, px(config.goal()), py(config.goal()), config.goal_radius * scale + 2, 0, 2 * M_PI);
  cairo_fill(cr);
  SetColor(cr, kGrey);
  cairo_arc(cr, px(config.start()), py(config.start()), 4, 0, 2 * M_PI);
  cairo_fill(cr);
  // Paths.
  auto polyline = [&](const std::vector<Eigen::Vector2d>& points, const Rgb& color) {
    SetColor(cr, color, 0.8);
    cairo_set_line_width(cr, 1.5);
    for (size_t i = 0; i < points.size(); ++i) {
      if (i == 0)
        cairo_move_to(cr, px(points[i]), py(points[i]));
      else
        cairo_line_to(cr, px(points[i]), py(points[i]));
    }
    cairo_stroke(cr);
  };
  polyline(e.obstacle, kGreen);
  polyline(e.agent, kRed);
  for (size_t t = 0; t < e.p.size() && t + 1 < e.agent.size(); ++t) {
    if (e.p[t] < 0.5) continue;  // the human's steps, thicker
    SetColor(cr, {0.55, 0.0, 0.35});
    cairo_set_line_width(cr, 3.5);
    cairo_move_to(cr, px(e.agent[t]), py(e.agent[t]));
    cairo_line_to(cr, px(e.agent[t + 1]), py(e.agent[t + 1]));
    cairo_stroke(cr);
  }
  SetColor(cr, {0, 0, 0});
  cairo_set_line_width(cr, 1.0);
  for (size_t t = 0; t < e.touching.size() && t + 1 < e.agent.size(); ++t) {
    if (!e.touching[t]) continue;
    cairo_arc(cr, px(e.agent[t + 1]), py(e.agent[t + 1]), 3, 0, 2 * M_PI);
    cairo_stroke(cr);
  }
  // Bodies at the last step.
  auto body = [&](const Eigen::Vector2d& p, double radius, const Rgb& color) {
    cairo_arc(cr, px(p), py(p), radius * scale, 0, 2 * M_PI);
    SetColor(cr, color, 0.45);
    cairo_fill_preserve(cr);
    SetColor(cr, color);
    cairo_set_line_width(cr, 1.5);
    cairo_stroke(cr);
  };
  if (!e.obstacle.empty()) body(e.obstacle.back(), config.obstacle_radius, kGreen);
  if (!e.agent.empty()) body(e.agent.back(), config.agent_radius, kRed);
  cairo_restore(cr);
}

}  // namespace

void WriteLinePlots(const std::string& path, const std::vector<LinePanel>& panels, int panel_width,
                    int panel_height) {
  const int n = std::max<int>(1, panels.size());
  cairo_t* cr = nullptr;
  cairo_surface_t* surface = NewSurface(n * panel_width, panel_height, &cr);
  for (size_t i = 0; i < panels.size(); ++i) {
    DrawLinePanel(cr, panels[i], double(i) * panel_width, 0, panel_width, panel_height);
  }
  cairo_destroy(cr);
  SavePng(surface, path);
}

void WriteTrajectoryFigure(const std::string& path, const GameConfig& config,
                           const std::vector<TrajectoryPanel>& panels, int panel_size) {
  const int n = std::max<int>(1, panels.size());
  cairo_t* cr = nullptr;
  cairo_surface_t* surface = NewSurface(n * panel_size, panel_size, &cr);
  for (size_t i = 0; i < panels.size(); ++i) {
    DrawTrajectoryPanel(cr, config, panels[i], double(i) * panel_size, 0, panel_size);
  }
  cairo_destroy(cr);
  SavePng(surface, path);
}

void WriteAssistanceFigure(const std::string& path, const std::vector<TrajectoryPanel>& panels,
                           int panel_width, int panel_height) {
  std::vector<LinePanel> lines;
  for (const TrajectoryPanel& panel : panels) {
    LinePanel line;
    line.title = panel.title;
    line.x_label = "step t";
    line.y_label = std::string(1, 'p');
    line.y_min = 0.0;
    line.y_max = 1.0;
    line.series.push_back({{}, panel.episode.p, "p executed", kRed, 1.5, false});
    const auto it = panel.episode.extras.find("p_pred");
    if (it != panel.episode.extras.end()) {
      line.series.push_back({{}, it->second, "p predicted", kBlue, 1.5, true});
    }
    lines.push_back(std::move(line));
  }
  WriteLinePlots(path, lines, panel_width, panel_height);
}

void WriteLearningCurve(const std::string& path, const std::vector<double>& train_loss,
                        const std::vector<double>& validation_loss,
                        const std::vector<double>& epochs, const std::string& title, bool log_y) {
  std::vector<double> x = epochs;
  if (x.empty()) {
    const size_t n = std::max(train_loss.size(), validation_loss.size());
    for (size_t i = 0; i < n; ++i) x.push_back(double(i + 1));
  }
  LinePanel panel;
  panel.title = title;
  panel.x_label = "epoch";
  panel.y_label = "loss";
  panel.log_y = log_y;
  std::vector<double> xt(x.begin(), x.begin() + std::min(x.size(), train_loss.size()));
  panel.series.push_back({xt, train_loss, "train", kBlue, 1.5, false});
  if (!validation_loss.empty()) {
    std::vector<double> xv(x.begin(), x.begin() + std::min(x.size(), validation_loss.size()));
    panel.series.push_back({xv, validation_loss, "validation", kRed, 1.5, false});
  }
  WriteLinePlots(path, {panel}, 560, 360);
}

}  // namespace assistopt::toy2d
