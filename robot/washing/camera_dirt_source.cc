#include "robot/washing/camera_dirt_source.h"

#include <chrono>
#include <stdexcept>

namespace assistopt::robot::washing {

DirtSource CameraDirtSource(Pr2Driver& driver, const DirtDetectorOptions& options,
                            DirtSourceStats* stats) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument("DirtDetectorOptions: " + error);
  return [&driver, options, stats]() -> std::optional<Eigen::Vector3d> {
    const auto t0 = std::chrono::steady_clock::now();
    DirtSourceStats ignored;
    DirtSourceStats& st = stats ? *stats : ignored;
    ++st.calls;
    auto done = [&] {
      st.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    RgbImage image;
    ObjectBox box;
    std::string why;
    if (!driver.GetCameraImage(&image, &why) || !driver.GetObjectBox(&box, &why)) {
      ++st.refused;
      st.last_reason = why;
      done();
      return std::nullopt;
    }
    const DirtDetection d = DetectDirt(image, box, options);
    done();
    if (!d.found) {
      st.last_reason = d.reason;
      return std::nullopt;
    }
    ++st.found;
    return d.point;
  };
}

}  // namespace assistopt::robot::washing
