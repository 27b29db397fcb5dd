#include "robot/washing/figures.h"

#include <cairo.h>

#include <cstdint>
#include <stdexcept>

#include "core/atomic_file.h"

namespace assistopt::robot::washing {
namespace {

cairo_status_t AppendPng(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

// Encodes the surface (and destroys it), then writes the PNG atomically.
void Finish(cairo_surface_t* surface, const std::string& path) {
  std::string png;
  const cairo_status_t st = cairo_surface_write_to_png_stream(surface, AppendPng, &png);
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error("cannot encode PNG '" + path + "': " + cairo_status_to_string(st));
  }
  core::WriteFileAtomically(path, png);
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

}  // namespace assistopt::robot::washing
