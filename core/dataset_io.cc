#include "core/dataset_io.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/internal/layout_json.h"
#include "core/message.h"
#include "core/strict_json.h"

namespace assistopt::core {

namespace {

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (char ch : line) {
    if (ch == ',') {
      cells.push_back(cell);
      cell.clear();
    } else if (ch != '\r') {
      cell += ch;
    }
  }
  cells.push_back(cell);
  for (auto& c : cells) {
    const auto b = c.find_first_not_of(" \t");
    const auto e = c.find_last_not_of(" \t");
    c = b == std::string::npos ? std::string() : c.substr(b, e - b + 1);
  }
  return cells;
}

std::string FormatDouble(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

}  // namespace

namespace {

// Values beyond this are refused: the normaliser squares them (1e200 made its scale inf).
constexpr double kMaxMagnitude = 1e100;

// A plain decimal number: [+-] digits [. digits] [(e|E) [+-] digits], at least one digit
// before the exponent. No hex floats, inf, nan or spaces (issue 15 D8).
bool IsDecimalNumber(const std::string& s) {
  size_t i = 0;
  const size_t n = s.size();
  if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
  size_t digits = 0;
  while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  if (i < n && s[i] == '.') {
    ++i;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++digits;
  }
  if (digits == 0) return false;
  if (i < n && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < n && (s[i] == '+' || s[i] == '-')) ++i;
    size_t exponent = 0;
    while (i < n && std::isdigit(static_cast<unsigned char>(s[i]))) ++i, ++exponent;
    if (exponent == 0) return false;
  }
  return i == n;
}

}  // namespace

void SaveEpisodeCsv(const Episode& episode, const Layout& layout, const std::string& path) {
  if (episode.x.cols() != layout.dim()) {
    throw std::invalid_argument("cannot save '" + path + "': episode has " +
                                std::to_string(episode.x.cols()) + " columns, layout has " +
                                std::to_string(layout.dim()));
  }
  std::string out;
  for (int j = 0; j < layout.dim(); ++j) out += (j ? "," : "") + layout.names()[j];
  out += "\n";
  for (Eigen::Index t = 0; t < episode.x.rows(); ++t) {
    for (Eigen::Index j = 0; j < episode.x.cols(); ++j) {
      if (j) out += ',';
      out += FormatDouble(episode.x(t, j));
    }
    out += '\n';
  }
  WriteFileAtomically(path, out);
}

StepMatrix LoadEpisodeCsv(const std::string& path, const Layout& layout) {
  const std::string text = ReadFile(path);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  auto fail = [&](const std::string& why) -> std::runtime_error {
    return std::runtime_error(path + ":" + std::to_string(line_no) + ": " + why);
  };
  if (!std::getline(in, line)) {
    line_no = 1;
    throw fail("empty file (expected a header row with the columns " + layout.Describe() + ")");
  }
  line_no = 1;
  // A UTF-8 byte-order mark (spreadsheet exports write one) is not part of the first name
  // (issue 15 D12: it showed only as "missing column").
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);
  const std::vector<std::string> header = SplitCsvLine(line);
  // Column of the file holding each layout dimension.
  std::vector<int> source(layout.dim(), -1);
  for (size_t c = 0; c < header.size(); ++c) {
    const int idx = layout.IndexOf(header[c]);
    if (idx < 0) continue;
    if (source[idx] >= 0) throw fail("column '" + header[c] + "' appears twice");
    source[idx] = static_cast<int>(c);
  }
  for (int j = 0; j < layout.dim(); ++j) {
    if (source[j] < 0)
      throw fail("missing column '" + layout.names()[j] + "' (layout " + layout.Describe() + ")");
  }
  std::vector<double> values;
  long long rows = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = SplitCsvLine(line);
    if (cells.size() != header.size()) {
      throw fail("has " + std::to_string(cells.size()) + " cells, the header has " +
                 std::to_string(header.size()));
    }
    for (int j = 0; j < layout.dim(); ++j) {
      const std::string& cell = cells[source[j]];
      char* end = nullptr;
      errno = 0;
      const double v = IsDecimalNumber(cell) ? std::strtod(cell.c_str(), &end) : std::nan("");
      // strtod reports ERANGE for a subnormal too (which the %.17g writer can produce):
      // only an overflow is an error (issue 15 D8).
      const bool overflow = errno == ERANGE && !(std::fabs(v) < std::numeric_limits<double>::min());
      if (cell.empty() || end != cell.c_str() + cell.size() || overflow || !std::isfinite(v)) {
        throw fail("column " + std::to_string(source[j] + 1) + " ('" + layout.names()[j] + "'): '" +
                   ClipForMessage(cell, 40) + "' is not a finite decimal number");
      }
      if (std::fabs(v) > kMaxMagnitude) {
        throw fail(
            "column " + std::to_string(source[j] + 1) + " ('" + layout.names()[j] +
            "'): " + ClipForMessage(cell, 40) +
            " is out of range (|value| <= 1e100, so that the normaliser's squares stay finite)");
      }
      if (j == layout.p_index() && (v < 0.0 || v > 1.0)) {
        throw fail("column " + std::to_string(source[j] + 1) + " ('" + layout.names()[j] +
                   "'): p = " + cell + " is outside [0, 1]");
      }
      values.push_back(v);
    }
    ++rows;
  }
  StepMatrix x(rows, layout.dim());
  if (rows > 0) x = Eigen::Map<StepMatrix>(values.data(), rows, layout.dim());
  return x;
}

void SaveDataset(const Dataset& dataset, const std::string& directory) {
  dataset.Validate();
  std::filesystem::create_directories(directory);
  // Rewriting a dataset in place: the old manifest goes first, so a write that stops
  // half-way (killed, disk full) leaves a folder that does not load, never the old
  // manifest over a mix of old and new episodes (issue 15 D1).
  std::filesystem::remove(directory + "/manifest.json");
  nlohmann::json episodes = nlohmann::json::array();
  for (size_t i = 0; i < dataset.episodes.size(); ++i) {
    const Episode& e = dataset.episodes[i];
    char name[48];
    std::snprintf(name, sizeof(name), "episode_%04zu.csv", i);
    SaveEpisodeCsv(e, dataset.layout, directory + "/" + name);
    episodes.push_back({{"file", name},
                        {"task", e.task},
                        {"object", e.object},
                        {"seed", e.seed},
                        {"outcome", e.outcome},
                        {"extra", e.extra}});
  }
  const nlohmann::json manifest = {{"format", "assistopt-dataset"},
                                   {"version", kDatasetFormatVersion},
                                   {"layout", internal::LayoutToJson(dataset.layout)},
                                   {"episodes", episodes}};
  // The manifest is written last: a dataset is complete once it exists.
  WriteFileAtomically(directory + "/manifest.json", manifest.dump(2) + "\n");
  // Episodes of an earlier, longer dataset in the same folder are not part of this one.
  for (size_t i = dataset.episodes.size();; ++i) {
    char name[48];
    std::snprintf(name, sizeof(name), "episode_%04zu.csv", i);
    if (!std::filesystem::remove(directory + "/" + name)) break;
  }
}

Dataset LoadDataset(const std::string& directory) {
  const std::string path = directory + "/manifest.json";
  nlohmann::json manifest;
  try {
    manifest = ParseStrictJson(ReadFile(path));  // a repeated key or a NUL byte is refused too
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  auto field = [&](const char* key) -> const nlohmann::json& {
    if (!manifest.is_object() || !manifest.contains(key))
      throw std::runtime_error(path + ": missing field '" + key + "'");
    return manifest[key];
  };
  if (field("format") != "assistopt-dataset") {
    throw std::runtime_error(path + ": field 'format' is " + field("format").dump() +
                             ", expected \"assistopt-dataset\"");
  }
  // Compared as JSON numbers, not after get<int>() (4294967297 was read as 1: issue 15 D10).
  if (!field("version").is_number_integer() || field("version") != kDatasetFormatVersion) {
    throw std::runtime_error(path + ": field 'version' is " + field("version").dump() +
                             ", this build reads " + std::to_string(kDatasetFormatVersion));
  }
  Dataset dataset;
  dataset.layout = internal::LayoutFromJson(field("layout"), path);
  const nlohmann::json& list = field("episodes");
  if (!list.is_array()) throw std::runtime_error(path + ": field 'episodes' must be an array");
  std::map<std::string, size_t> files;  // an episode listed twice would sit in training and
                                        // validation at once (issue 15 D9)
  for (size_t i = 0; i < list.size(); ++i) {
    const nlohmann::json& item = list[i];
    const std::string where = path + ": episodes[" + std::to_string(i) + "]";
    Episode e;
    try {
      const std::string file = item.at("file").get<std::string>();
      if (file.empty() || file.find("..") != std::string::npos || file[0] == '/') {
        throw std::runtime_error(where + ": field 'file' must be a plain relative name, got '" +
                                 ClipForMessage(file) + "'");
      }
      e.task = item.value("task", "");
      e.object = item.value("object", "");
      if (const auto [it, fresh] = files.emplace(file, i); !fresh)
        throw std::runtime_error(where + ": file '" + ClipForMessage(file) +
                                 "' is already episodes[" + std::to_string(it->second) + "]");
      if (item.contains("seed")) {  // a whole number in int64 (1.5 and 1e30 were coerced: D10)
        const nlohmann::json& seed = item["seed"];
        if (!seed.is_number_integer() ||
            (seed.is_number_unsigned() && seed.get<unsigned long long>() > 9223372036854775807ull))
          throw std::runtime_error(where + ": field 'seed' must be a whole number in int64, got " +
                                   seed.dump());
        e.seed = seed.get<long long>();
      }
      e.outcome = item.value("outcome", "");
      if (item.contains("extra")) e.extra = item["extra"].get<std::map<std::string, std::string>>();
      e.x = LoadEpisodeCsv(directory + "/" + file, dataset.layout);
      // A header without rows failed later as "trainer: episode 0 has 0 rows", naming no file.
      if (e.x.rows() == 0)
        throw std::runtime_error(directory + "/" + file + ": no rows (an episode has a step)");
    } catch (const nlohmann::json::exception& ex) {
      throw std::runtime_error(where + ": " + ClipForMessage(ex.what(), 200));
    }
    dataset.episodes.push_back(std::move(e));
  }
  return dataset;
}

}  // namespace assistopt::core
