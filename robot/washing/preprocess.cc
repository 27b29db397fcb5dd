#include "robot/washing/preprocess.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <type_traits>

#include "core/message.h"

namespace assistopt::robot::washing {
namespace {

using nlohmann::json;

void CheckWidth(const core::StepMatrix& x, const core::Layout& layout, const char* what) {
  if (x.cols() != layout.dim())
    throw std::invalid_argument(std::string(what) + ": x has " + std::to_string(x.cols()) +
                                " columns, the layout " + std::to_string(layout.dim()));
}

const char* LivePName(LiveP p) { return p == LiveP::kRow ? "row" : "zero"; }

[[noreturn]] void JsonFail(const std::string& key, const std::string& what) {
  throw std::runtime_error("preprocess JSON: key '" + key + "': " + what);
}

}  // namespace

bool PreprocessConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& m) {
    if (error) *error = m;
    return false;
  };
  if (smoothing_window < 1 || smoothing_window > 50)
    return fail("smoothing_window = " + std::to_string(smoothing_window) + " is outside [1, 50]");
  if (augment_copies < 0 || augment_copies > 100)
    return fail("augment_copies = " + std::to_string(augment_copies) + " is outside [0, 100]");
  if (!(augment_u_std >= 0 && augment_u_std <= 10))  // rad; 1e308 drowned u (hostile input)
    return fail("augment_u_std = " + core::NumberText(augment_u_std) + " must lie in [0, 10]");
  if (!keep_original && augment_copies == 0)
    return fail("keep_original = false with augment_copies = 0 leaves no data");
  return true;
}

std::string PreprocessConfigToJson(const PreprocessConfig& c) {
  json j;
  j["smoothing_window"] = c.smoothing_window;
  j["filter_by_p"] = c.filter_by_p;
  j["live_p"] = LivePName(c.live_p);
  j["augment_copies"] = c.augment_copies;
  j["augment_u_std"] = c.augment_u_std;
  j["augment_seed"] = c.augment_seed;
  j["keep_original"] = c.keep_original;
  return j.dump();
}

PreprocessConfig PreprocessConfigFromJson(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("preprocess JSON: parse error: ") + e.what());
  }
  if (!j.is_object()) throw std::runtime_error("preprocess JSON: must be an object");
  static const std::set<std::string> kKeys = {"smoothing_window", "filter_by_p",   "live_p",
                                              "augment_copies",   "augment_u_std", "augment_seed",
                                              "keep_original"};
  for (const auto& [k, v] : j.items())
    if (!kKeys.count(k)) JsonFail(k, "unknown key");
  // Every key is required: a default filled in silently could hide a mismatch with the
  // transform a model was trained with.
  for (const std::string& k : kKeys)
    if (!j.contains(k)) JsonFail(k, "missing");
  PreprocessConfig c;
  auto integer = [&](const char* k, auto* out) {
    if (!j[k].is_number_integer()) JsonFail(k, "must be an integer");
    if (std::is_unsigned_v<std::remove_pointer_t<decltype(out)>> && !j[k].is_number_unsigned())
      JsonFail(k, "must be >= 0");
    *out = j[k].get<std::remove_pointer_t<decltype(out)>>();
  };
  auto boolean = [&](const char* k, bool* out) {
    if (!j[k].is_boolean()) JsonFail(k, "must be true or false");
    *out = j[k].get<bool>();
  };
  integer("smoothing_window", &c.smoothing_window);
  integer("augment_copies", &c.augment_copies);
  integer("augment_seed", &c.augment_seed);
  boolean("filter_by_p", &c.filter_by_p);
  boolean("keep_original", &c.keep_original);
  if (!j["augment_u_std"].is_number()) JsonFail("augment_u_std", "must be a number");
  c.augment_u_std = j["augment_u_std"].get<double>();
  const json& live = j["live_p"];
  if (!live.is_string() || (live != "row" && live != "zero"))
    JsonFail("live_p", "must be \"row\" or \"zero\"");
  c.live_p = live == "row" ? LiveP::kRow : LiveP::kZero;
  std::string error;
  if (!c.IsValid(&error)) throw std::runtime_error("preprocess JSON: " + error);
  return c;
}

bool SameRunTimeTransform(const PreprocessConfig& a, const PreprocessConfig& b) {
  return a.smoothing_window == b.smoothing_window && a.filter_by_p == b.filter_by_p &&
         a.live_p == b.live_p;
}

core::StepMatrix SmoothRobotState(const core::StepMatrix& x, const core::Layout& layout,
                                  int window) {
  CheckWidth(x, layout, "SmoothRobotState");
  if (window < 1) throw std::invalid_argument("SmoothRobotState: window must be >= 1");
  const core::Range s = layout.s_robot();
  core::StepMatrix out = x;
  for (int t = 0; t < x.rows(); ++t) {
    const int first = std::max(0, t - window + 1);
    out.row(t).segment(s.begin, s.size) =
        x.block(first, s.begin, t - first + 1, s.size).colwise().mean();
  }
  return out;
}

core::StepMatrix FilterRobotStateByP(const core::StepMatrix& x, const core::Layout& layout) {
  CheckWidth(x, layout, "FilterRobotStateByP");
  const core::Range s = layout.s_robot();
  core::StepMatrix out = x;
  for (int t = 0; t < x.rows(); ++t)
    out.row(t).segment(s.begin, s.size) *= 1.0 - x(t, layout.p_index());
  return out;
}

core::StepMatrix AddControlNoise(const core::StepMatrix& x, const core::Layout& layout, double std,
                                 core::Rng& rng) {
  CheckWidth(x, layout, "AddControlNoise");
  const core::Range u = layout.u();
  core::StepMatrix out = x;
  for (int t = 0; t < x.rows(); ++t)
    for (int i = u.begin; i < u.end(); ++i) out(t, i) += rng.Normal(0.0, std);
  return out;
}

core::Episode PreprocessEpisode(const core::Episode& episode, const core::Layout& layout,
                                const PreprocessConfig& config) {
  std::string error;
  if (!config.IsValid(&error)) throw std::invalid_argument("PreprocessConfig: " + error);
  core::Episode out = episode;
  out.x = SmoothRobotState(episode.x, layout, config.smoothing_window);
  if (config.filter_by_p) {
    // The filter scales the smoothed torques by this step's p.
    out.x = FilterRobotStateByP(out.x, layout);
  }
  out.extra["preprocessing"] = PreprocessConfigToJson(config);
  return out;
}

std::vector<core::Episode> AugmentEpisodes(const std::vector<core::Episode>& episodes,
                                           const core::Layout& layout,
                                           const PreprocessConfig& config) {
  std::string error;
  if (!config.IsValid(&error)) throw std::invalid_argument("PreprocessConfig: " + error);
  std::vector<core::Episode> out;
  if (config.keep_original) out = episodes;
  core::Rng rng(config.augment_seed);
  for (const core::Episode& e : episodes) {
    for (int k = 1; k <= config.augment_copies; ++k) {
      core::Episode copy = e;
      copy.x = AddControlNoise(e.x, layout, config.augment_u_std, rng);
      copy.extra["augment_copy"] = std::to_string(k);
      out.push_back(std::move(copy));
    }
  }
  return out;
}

core::Dataset PreprocessDataset(const core::Dataset& data, const PreprocessConfig& config) {
  data.Validate();
  core::Dataset out;
  out.layout = data.layout;
  for (const core::Episode& e : AugmentEpisodes(data.episodes, data.layout, config))
    out.episodes.push_back(PreprocessEpisode(e, data.layout, config));
  return out;
}

LivePreprocessor::LivePreprocessor(const PreprocessConfig& config, core::Layout layout)
    : config_(config), layout_(std::move(layout)) {
  std::string error;
  if (!config_.IsValid(&error)) throw std::invalid_argument("PreprocessConfig: " + error);
}

Eigen::VectorXd LivePreprocessor::Step(const Eigen::VectorXd& x_raw) {
  if (x_raw.size() != layout_.dim())
    throw std::invalid_argument("LivePreprocessor: row has " + std::to_string(x_raw.size()) +
                                " entries, the layout " + std::to_string(layout_.dim()));
  const core::Range s = layout_.s_robot();
  const Eigen::VectorXd raw = x_raw.segment(s.begin, s.size);
  Eigen::VectorXd sum = Eigen::VectorXd::Zero(s.size);
  for (const Eigen::VectorXd& h : history_) sum += h;  // oldest first, as the batch mean
  sum += raw;
  Eigen::VectorXd out = x_raw;
  out.segment(s.begin, s.size) = sum / static_cast<double>(history_.size() + 1);
  const double p = config_.live_p == LiveP::kRow ? x_raw[layout_.p_index()] : 0.0;
  if (config_.filter_by_p) out.segment(s.begin, s.size) *= 1.0 - p;
  history_.push_back(raw);
  if (static_cast<int>(history_.size()) > config_.smoothing_window - 1)
    history_.erase(history_.begin());
  return out;
}

void StorePreprocessConfig(core::AutoregressiveModel& model, const PreprocessConfig& config) {
  std::string error;
  if (!config.IsValid(&error)) throw std::invalid_argument("PreprocessConfig: " + error);
  model.metadata()[kPreprocessMetadataKey] = PreprocessConfigToJson(config);
}

PreprocessConfig StoredPreprocessConfig(const core::AutoregressiveModel& model) {
  const auto it = model.metadata().find(kPreprocessMetadataKey);
  if (it == model.metadata().end())
    throw std::runtime_error(std::string("model metadata has no '") + kPreprocessMetadataKey +
                             "' (trained without a recorded preprocessing)");
  try {
    return PreprocessConfigFromJson(it->second);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("model metadata '") + kPreprocessMetadataKey +
                             "': " + e.what());
  }
}

void RequireMatchingPreprocess(const core::AutoregressiveModel& model,
                               const PreprocessConfig& applied) {
  const PreprocessConfig stored = StoredPreprocessConfig(model);
  if (!SameRunTimeTransform(stored, applied))
    throw std::runtime_error("preprocessing mismatch: the model was trained with " +
                             PreprocessConfigToJson(stored) + ", the caller applies " +
                             PreprocessConfigToJson(applied) +
                             " (smoothing_window, filter_by_p and live_p must agree)");
}

}  // namespace assistopt::robot::washing
