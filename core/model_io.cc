// Model file format, version 1 (all text lines end in '\n'):
//
//   assistopt-model                magic
//   version 1
//   header <N>                     N bytes of JSON follow: layout, hidden,
//   <N bytes JSON>                 normaliser offset/scale, metadata
//   weights <K>                    K little-endian IEEE doubles follow
//   <8K bytes>
//   checksum <16 hex digits>       FNV-1a 64 of every byte before this line
#include <bit>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/internal/layout_json.h"
#include "core/message.h"
#include "core/model.h"
#include "core/strict_json.h"

namespace assistopt::core {

namespace {

static_assert(std::endian::native == std::endian::little,
              "model files assume a little-endian host");

constexpr char kMagic[] = "assistopt-model\n";
// Bounds of what a model file may claim (the paper's model: hidden 39, a few 100 kB).
constexpr long long kMaxHidden = 4096;
constexpr unsigned long long kMaxModelFileBytes = 1ull << 30;

uint64_t Fnv1a64(std::string_view bytes) {
  uint64_t h = 1469598103934665603ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

std::vector<double> ToVector(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }

class Reader {
 public:
  Reader(const std::string& path, const std::string& bytes) : path_(path), bytes_(bytes) {}

  [[noreturn]] void Fail(const std::string& why) const {
    throw std::runtime_error("model file '" + path_ + "': " + why);
  }

  // Reads "<key> <value>\n" and returns value.
  std::string Line(const std::string& key) {
    const size_t nl = bytes_.find('\n', pos_);
    if (nl == std::string::npos) Fail("truncated before field '" + key + "'");
    const std::string line = bytes_.substr(pos_, nl - pos_);
    if (line.rfind(key + " ", 0) != 0)
      Fail("expected field '" + key + "', found '" + line.substr(0, 40) + "'");
    pos_ = nl + 1;
    return line.substr(key.size() + 1);
  }

  long long Count(const std::string& key, long long max) {
    const std::string v = Line(key);
    char* end = nullptr;
    errno = 0;
    const long long n = std::strtoll(v.c_str(), &end, 10);
    if (errno || end == v.c_str() || *end != '\0' || n < 0 || n > max) {
      Fail("field '" + key + "' has invalid value '" + ClipForMessage(v) + "'");
    }
    return n;
  }

  std::string_view Bytes(size_t n, const std::string& what) {
    if (bytes_.size() - pos_ < n) Fail("truncated inside " + what);
    std::string_view v(bytes_.data() + pos_, n);
    pos_ += n;
    return v;
  }

  size_t pos() const { return pos_; }
  const std::string& bytes() const { return bytes_; }

 private:
  const std::string& path_;
  const std::string& bytes_;
  size_t pos_ = 0;
};

}  // namespace

namespace {
constexpr double kMaxModelWeight = 1e6;
}  // namespace

void SaveModel(const AutoregressiveModel& model, const std::string& path) {
  const auto& flat = model.weights().flat();
  for (Eigen::Index i = 0; i < flat.size(); ++i)
    if (!std::isfinite(flat[i]))
      throw std::runtime_error("SaveModel '" + path + "': weight " + std::to_string(i) +
                               " is not finite; a diverged model is not written");
  nlohmann::json header = {
      {"layout", internal::LayoutToJson(model.layout())},
      {"hidden", model.hidden()},
      {"cell", "lstm"},
      {"normalizer",
       {{"offset", ToVector(model.normalizer().offset())},
        {"scale", ToVector(model.normalizer().scale())}}},
      {"metadata", model.metadata()},
  };
  const std::string header_text = header.dump();
  const Eigen::VectorXd& w = model.weights().flat();
  std::string out = kMagic;
  out += "version " + std::to_string(kModelFileVersion) + "\n";
  out += "header " + std::to_string(header_text.size()) + "\n" + header_text;
  out += "weights " + std::to_string(w.size()) + "\n";
  out.append(reinterpret_cast<const char*>(w.data()),
             sizeof(double) * static_cast<size_t>(w.size()));
  char sum[40];
  std::snprintf(sum, sizeof(sum), "checksum %016" PRIx64 "\n", Fnv1a64(out));
  out += sum;
  WriteFileAtomically(path, out);
}

AutoregressiveModel LoadModel(const std::string& path) {
  // A regular file of bounded size (issue 15 D13: /dev/zero was read until memory ran out).
  const std::string bytes = ReadRegularFile(path, kMaxModelFileBytes);
  Reader r(path, bytes);
  if (bytes.compare(0, std::strlen(kMagic), kMagic) != 0)
    r.Fail("not an assistopt model (bad magic)");
  r.Bytes(std::strlen(kMagic), "magic");
  const long long version = r.Count("version", 1 << 20);
  if (version != kModelFileVersion) {
    r.Fail("version " + std::to_string(version) + " is not supported (this build reads version " +
           std::to_string(kModelFileVersion) + ")");
  }
  const long long header_size = r.Count("header", 1 << 26);
  const std::string_view header_text = r.Bytes(static_cast<size_t>(header_size), "the header");
  const long long n_weights = r.Count("weights", 1LL << 32);
  const std::string_view weight_bytes =
      r.Bytes(static_cast<size_t>(n_weights) * sizeof(double), "the weights");
  const size_t checked = r.pos();
  const std::string sum_text = r.Line("checksum");
  char expected[20];
  std::snprintf(expected, sizeof(expected), "%016" PRIx64,
                Fnv1a64(std::string_view(bytes).substr(0, checked)));
  if (sum_text != expected)
    r.Fail("checksum mismatch (file is corrupt): stored " + sum_text + ", computed " + expected);
  if (r.pos() != bytes.size()) r.Fail("trailing bytes after the checksum");

  nlohmann::json header;
  try {
    header = ParseStrictJson(header_text);  // a repeated key or a NUL byte is refused too
  } catch (const std::invalid_argument& e) {
    r.Fail(std::string("header: ") + e.what());
  }
  // An array or a number parses too, and then failed as "cannot use value() with array".
  if (!header.is_object()) r.Fail("header is not a JSON object");
  for (const auto& [key, value] : header.items())
    if (key != "layout" && key != "hidden" && key != "cell" && key != "normalizer" &&
        key != "metadata")
      r.Fail("field '" + ClipForMessage(key) + "' is not a model header field");
  const Layout layout = internal::LayoutFromJson(header.value("layout", nlohmann::json()),
                                                 "model file '" + path + "'");
  int hidden = 0;
  std::vector<double> offset, scale;
  std::map<std::string, std::string> metadata;
  try {
    // Strict header (issue 15 D11): an integer hidden size in range, the one cell we have.
    const nlohmann::json& h = header.at("hidden");
    if (!h.is_number_integer()) r.Fail("field 'hidden' must be an integer, not " + h.dump());
    // 2^63 and above parse as unsigned and wrapped negative in get<long long>() (hostile
    // input: "field 'hidden' = -9223372036854775808"); the message quotes the text as written.
    const bool too_big = h.is_number_unsigned() && h.get<unsigned long long>() > kMaxHidden;
    const long long hidden_ll = too_big ? kMaxHidden + 1 : h.get<long long>();
    if (hidden_ll < 1 || hidden_ll > kMaxHidden)
      r.Fail("field 'hidden' = " + ClipForMessage(h.dump(), 40) + " is outside [1, " +
             std::to_string(kMaxHidden) + "]");
    hidden = static_cast<int>(hidden_ll);
    if (!header.contains("cell") || header.at("cell") != "lstm")
      r.Fail("field 'cell' must be \"lstm\", not " + (header.contains("cell")
                                                          ? ClipForMessage(header.at("cell").dump())
                                                          : std::string("missing")));
    offset = header.at("normalizer").at("offset").get<std::vector<double>>();
    scale = header.at("normalizer").at("scale").get<std::vector<double>>();
    if (header.contains("metadata"))
      metadata = header["metadata"].get<std::map<std::string, std::string>>();
  } catch (const nlohmann::json::exception& e) {
    r.Fail("header field missing or malformed: " + ClipForMessage(e.what(), 200));
  }
  if (hidden <= 0) r.Fail("field 'hidden' has invalid value " + std::to_string(hidden));
  if (static_cast<int>(offset.size()) != layout.dim() ||
      static_cast<int>(scale.size()) != layout.dim()) {
    r.Fail("field 'normalizer' has " + std::to_string(offset.size()) + " offsets and " +
           std::to_string(scale.size()) + " scales, the layout has " +
           std::to_string(layout.dim()) + " dimensions");
  }
  // Sizes checked before anything is allocated (issue 15 D7: hidden 5000 allocated ~800 MB
  // before the count was compared).
  const LstmShape shape{layout.dim(), hidden, layout.dim()};
  if (n_weights != shape.NumWeights()) {
    r.Fail("field 'weights' has " + std::to_string(n_weights) + " values, hidden " +
           std::to_string(hidden) + " and layout need " + std::to_string(shape.NumWeights()));
  }
  LstmWeights weights(shape);
  std::memcpy(weights.flat().data(), weight_bytes.data(), weight_bytes.size());
  // A model that diverged in training is all NaN; it must not load and run (issue 15 D2).
  for (Eigen::Index i = 0; i < weights.flat().size(); ++i)
    if (!std::isfinite(weights.flat()[i]))
      r.Fail("weight " + std::to_string(i) + " is not finite (" +
             core::NumberText(weights.flat()[i]) + ")");
  // Finite but absurd values under a valid checksum loaded and ran (hostile input): no trained
  // model comes near these bounds (its weights are O(1), its scales the data's spread).
  for (Eigen::Index i = 0; i < weights.flat().size(); ++i)
    if (std::abs(weights.flat()[i]) > kMaxModelWeight)
      r.Fail("weight " + std::to_string(i) + " is beyond 1e6 in size");
  for (size_t i = 0; i < scale.size(); ++i)
    if (std::isfinite(scale[i]) && std::isfinite(offset[i]) &&
        (!(scale[i] >= 1e-12 && scale[i] <= 1e12) || std::abs(offset[i]) > 1e12))
      r.Fail("field 'normalizer': dimension " + std::to_string(i) +
             " has a scale outside [1e-12, 1e12] or an offset beyond 1e12");
  Normalizer normalizer;
  try {
    normalizer = Normalizer(Eigen::Map<Eigen::VectorXd>(offset.data(), offset.size()),
                            Eigen::Map<Eigen::VectorXd>(scale.data(), scale.size()));
  } catch (const std::invalid_argument& e) {
    r.Fail("field 'normalizer': " + ClipForMessage(e.what(), 200));
  }
  AutoregressiveModel model(layout, normalizer, std::move(weights));
  model.metadata() = std::move(metadata);
  return model;
}

AutoregressiveModel LoadModel(const std::string& path, const Layout& expected) {
  AutoregressiveModel model = LoadModel(path);
  if (model.layout() != expected) {
    throw std::runtime_error("model file '" + path + "': layout mismatch: file has " +
                             model.layout().Describe() + ", expected " + expected.Describe());
  }
  return model;
}

}  // namespace assistopt::core
