#include "robot/washing/collect.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/layout.h"
#include "core/message.h"
#include "core/strict_json.h"
#include "robot/pr2_driver.h"

namespace assistopt::robot::washing {

namespace {

namespace fs = std::filesystem;

std::vector<double> AsVector(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

constexpr int kCsvColumns = 1 + kArmJoints + kBoxNumbers + kArmJoints + kArmJoints;  // + p_true
constexpr uintmax_t kMaxTrialFileBytes = 64ull << 20;

std::string Format(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// with_wrench: the person's wrench columns after p_true (trials since 2026-12-24).
std::vector<std::string> Header(bool with_truth, bool with_wrench = false) {
  std::vector<std::string> h{"time"};
  for (int j = 0; j < kArmJoints; ++j) h.push_back("effort_" + std::to_string(j));
  for (int j = 0; j < kBoxNumbers; ++j) h.push_back("box_" + std::to_string(j));
  for (int j = 0; j < kArmJoints; ++j) h.push_back("position_" + std::to_string(j));
  for (int j = 0; j < kArmJoints; ++j) h.push_back("command_" + std::to_string(j));
  if (with_truth) h.push_back("p_true");
  if (with_truth && with_wrench) {
    h.push_back("p_force");
    h.push_back("p_moment");
  }
  return h;
}

std::string ReadSmallFile(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw std::runtime_error(path + ": not a regular file");
  if (fs::file_size(path, ec) > kMaxTrialFileBytes)
    throw std::runtime_error(path + ": larger than 64 MiB, not a trial file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  if (!in.good() && !in.eof()) throw std::runtime_error(path + ": cannot be read");
  return s.str();
}

double ParseCell(const std::string& cell, const std::string& where) {
  if (cell.empty()) throw std::runtime_error(where + ": empty cell");
  char* end = nullptr;
  const double v = std::strtod(cell.c_str(), &end);
  if (end != cell.c_str() + cell.size() || !std::isfinite(v) ||
      cell.find_first_of("xXnN") != std::string::npos) {  // hex floats, nan, inf
    throw std::runtime_error(where + ": '" + cell.substr(0, 40) + "' is not a finite number");
  }
  return v;
}

// The header of effort_samples.csv for K samples per step: e<i>_<j>, i = 1..K, j = 0..13.
std::vector<std::string> SampleHeader(int samples) {
  std::vector<std::string> h;
  for (int i = 1; i <= samples; ++i)
    for (int j = 0; j < kArmJoints; ++j)
      h.push_back("e" + std::to_string(i) + "_" + std::to_string(j));
  return h;
}

// A comma-separated table: its header's cells in *header, one row of finite numbers per
// non-empty line, each as long as the header; errors name the file, line and cell.
std::vector<std::vector<double>> ReadTable(const std::string& path,
                                           std::vector<std::string>* header) {
  const std::string text = ReadSmallFile(path);
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty file");
  header->clear();
  {
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) header->push_back(c);
  }
  std::vector<std::vector<double>> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::vector<double> row;
    std::stringstream ls(line);
    std::string c;
    while (std::getline(ls, c, ',')) {
      row.push_back(ParseCell(
          c, path + ":" + std::to_string(line_no) + ":" + std::to_string(row.size() + 1)));
    }
    if (row.size() != header->size())
      throw std::runtime_error(path + ":" + std::to_string(line_no) + ": " +
                               std::to_string(row.size()) + " cells, header has " +
                               std::to_string(header->size()));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

int TrialRecord::effort_samples() const {
  return sampled_effort.size() == 0 ? 1 : static_cast<int>(sampled_effort.cols() / kArmJoints);
}

bool IsTrialOutcome(const std::string& outcome) {
  return std::find(std::begin(kTrialOutcomes), std::end(kTrialOutcomes), outcome) !=
         std::end(kTrialOutcomes);
}

void TrialRecord::Validate() const {
  if (!IsTrialOutcome(outcome)) {
    std::string known;
    for (const char* o : kTrialOutcomes) known += (known.empty() ? "" : ", ") + std::string(o);
    throw std::invalid_argument("trial " + object + " #" + std::to_string(trial) + ": outcome '" +
                                core::ClipForMessage(outcome, 40) + "' is not one of " + known);
  }
  const int T = length();
  auto check = [&](const Eigen::MatrixXd& m, int cols, const char* name) {
    if (m.rows() != T || m.cols() != cols) {
      throw std::invalid_argument("trial " + object + " #" + std::to_string(trial) + ": " + name +
                                  " is " + std::to_string(m.rows()) + " x " +
                                  std::to_string(m.cols()) + ", expected " + std::to_string(T) +
                                  " x " + std::to_string(cols));
    }
    if (!m.allFinite())
      throw std::invalid_argument("trial " + object + ": " + name + " has a non-finite value");
  };
  check(effort, kArmJoints, "effort");
  check(box, kBoxNumbers, "box");
  check(position, kArmJoints, "position");
  check(command, kArmJoints, "command");
  if (sampled_effort.size() != 0) {
    const Eigen::Index k = sampled_effort.cols() / kArmJoints;
    if (sampled_effort.cols() % kArmJoints != 0 || k < 2 || k > kMaxEffortSamples)
      throw std::invalid_argument(
          "trial " + object + ": sampled_effort has " + std::to_string(sampled_effort.cols()) +
          " columns, expected 14 K with K in [2, " + std::to_string(kMaxEffortSamples) + "]");
    check(sampled_effort, static_cast<int>(sampled_effort.cols()), "sampled_effort");
    // Sample K is the step's own state (RecordSamples): a file from another trial differs.
    for (int t = 0; t < T; ++t)
      for (int j = 0; j < kArmJoints; ++j)
        if (sampled_effort(t, (k - 1) * kArmJoints + j) != effort(t, j))
          throw std::invalid_argument(
              "trial " + object + ": sampled_effort's last sample of step " + std::to_string(t) +
              " is not the step's effort (joint " + std::to_string(j) + ")");
  }
  if (p_wrench.size() != 0) {
    if (p_true.empty())
      throw std::invalid_argument("trial " + object + ": p_wrench without p_true");
    check(p_wrench, 2, "p_wrench");
    if ((p_wrench.array() < 0).any())
      throw std::invalid_argument("trial " + object + ": p_wrench has a negative magnitude");
  }
  if (!p_true.empty() && static_cast<int>(p_true.size()) != T)
    throw std::invalid_argument("trial " + object + ": p_true has " +
                                std::to_string(p_true.size()) + " values, expected " +
                                std::to_string(T));
  for (double p : p_true)
    if (!(p >= 0 && p <= 1))
      throw std::invalid_argument("trial " + object + ": p_true outside [0, 1]");
  if (start_position.size() != 0 &&
      (start_position.size() != kArmJoints || !start_position.allFinite()))
    throw std::invalid_argument("trial " + object + ": start_position must be 14 finite angles");
  if (start_effort.size() != 0 && (start_effort.size() != kArmJoints || !start_effort.allFinite()))
    throw std::invalid_argument("trial " + object + ": start_effort must be 14 finite efforts");
  if (start_box.size() != 0 && (start_box.size() != kBoxNumbers || !start_box.allFinite()))
    throw std::invalid_argument("trial " + object + ": start_box must be 10 finite numbers");
  for (size_t k = 0; k < time.size(); ++k) {
    if (!std::isfinite(time[k]))
      throw std::invalid_argument("trial " + object + ": non-finite time");
    if (k > 0 && !(time[k] > time[k - 1]))
      throw std::invalid_argument("trial " + object + ": time[" + std::to_string(k) +
                                  "] = " + core::NumberText(time[k]) + " does not increase");
  }
  // Far beyond anything a PR2 reports (efforts of tens of N m, angles of a few rad, a box in
  // metres), below what overflows later ("invalid scale inf" in the normaliser, naming no file).
  constexpr double kMaxMagnitude = 1e6;
  for (const auto& [m, name] :
       {std::pair{&effort, "effort"}, std::pair{&box, "box"}, std::pair{&position, "position"},
        std::pair{&command, "command"}, std::pair{&sampled_effort, "sampled_effort"},
        std::pair{&p_wrench, "p_wrench"}})
    if (m->size() > 0 && m->cwiseAbs().maxCoeff() > kMaxMagnitude)
      throw std::invalid_argument("trial " + object + ": " + name + " has a value beyond 1e6");
  for (const auto& [v, name] :
       {std::pair{&start_position, "start_position"}, std::pair{&start_effort, "start_effort"},
        std::pair{&start_box, "start_box"}})
    if (v->size() > 0 && v->allFinite() && v->cwiseAbs().maxCoeff() > kMaxMagnitude)
      throw std::invalid_argument("trial " + object + ": " + name + " has a value beyond 1e6");
  if (object.empty() || object.find_first_of("/\\ ") != std::string::npos)
    throw std::invalid_argument("trial object name '" + object + "' is empty or not a plain name");
  if (trial < 0 || trial > 999)
    throw std::invalid_argument("trial index " + std::to_string(trial) + " is outside [0, 999]");
}

std::string TrialFolder(const std::string& object, int trial) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "_t%03d", trial);
  return object + buf;
}

void SaveTrial(const TrialRecord& r, const std::string& dir) {
  r.Validate();
  fs::create_directories(dir);
  const bool truth = !r.p_true.empty(), wrench = r.p_wrench.size() > 0;
  std::string csv;
  const auto header = Header(truth, wrench);
  for (size_t j = 0; j < header.size(); ++j) csv.append(j ? "," : "").append(header[j]);
  csv += "\n";
  for (int t = 0; t < r.length(); ++t) {
    csv += Format(r.time[t]);
    for (const Eigen::MatrixXd* m : {&r.effort, &r.box, &r.position, &r.command})
      for (Eigen::Index j = 0; j < m->cols(); ++j) csv.append(",").append(Format((*m)(t, j)));
    if (truth) csv.append(",").append(Format(r.p_true[t]));
    if (wrench)
      csv.append(",").append(Format(r.p_wrench(t, 0))).append(",").append(Format(r.p_wrench(t, 1)));
    csv += "\n";
  }
  core::WriteFileAtomically(dir + "/trial.csv", csv);
  if (r.effort_samples() > 1) {
    std::string samples;
    const auto h = SampleHeader(r.effort_samples());
    for (size_t j = 0; j < h.size(); ++j) samples.append(j ? "," : "").append(h[j]);
    samples += "\n";
    for (int t = 0; t < r.length(); ++t) {
      for (Eigen::Index j = 0; j < r.sampled_effort.cols(); ++j)
        samples.append(j ? "," : "").append(Format(r.sampled_effort(t, j)));
      samples += "\n";
    }
    core::WriteFileAtomically(dir + "/effort_samples.csv", samples);
  }
  nlohmann::json j = {{"format", "assistopt-washing-trial"},
                      {"version", 1},
                      {"phase", ToString(r.phase)},
                      {"object", r.object},
                      {"trial", r.trial},
                      {"seed", r.seed},
                      {"person", r.person},
                      {"steps", r.length()},
                      {"outcome", r.outcome},
                      {"metrics", r.metrics},
                      {"start_position", AsVector(r.start_position)},
                      {"start_effort", AsVector(r.start_effort)},
                      {"start_box", AsVector(r.start_box)}};
  if (r.effort_samples() > 1) j["effort_samples"] = r.effort_samples();
  core::WriteFileAtomically(dir + "/trial.json", j.dump(2) + "\n");
}

bool TrialDone(const std::string& dir) {
  std::error_code ec;
  return fs::is_regular_file(dir + "/trial.json", ec);
}

TrialRecord LoadTrial(const std::string& dir) {
  const std::string json_path = dir + "/trial.json", csv_path = dir + "/trial.csv";
  TrialRecord r;
  nlohmann::json j;
  long long steps = 0;
  int samples = 1;  // effort samples per step (trial.json "effort_samples", absent: 1)
  try {
    j = core::ParseStrictJson(ReadSmallFile(json_path));  // no repeated key, no NUL byte
    if (j.at("format").get<std::string>() != "assistopt-washing-trial")
      throw std::runtime_error("format is not assistopt-washing-trial");
    if (j.at("version").get<int>() != 1) throw std::runtime_error("version is not 1");
    // Whole numbers must be whole: 1.5 was read as 1 (hostile input).
    auto whole = [&j](const char* key) {
      const nlohmann::json& v = j.at(key);
      if (!v.is_number_integer())
        throw std::runtime_error(std::string("field '") + key + "' is not a whole number");
      return v;
    };
    r.phase = ParseWashPhase(j.at("phase").get<std::string>());
    r.object = j.at("object").get<std::string>();
    r.trial = whole("trial").get<int>();
    if (!whole("seed").is_number_unsigned()) throw std::runtime_error("field 'seed' is negative");
    r.seed = j.at("seed").get<unsigned long long>();
    steps = whole("steps").get<long long>();
    r.person = j.at("person").get<bool>();
    r.outcome = j.at("outcome").get<std::string>();
    r.metrics = j.at("metrics").get<std::map<std::string, double>>();
    auto vector = [&j](const char* key) {
      const std::vector<double> v = j.value(key, std::vector<double>{});
      return Eigen::VectorXd(Eigen::Map<const Eigen::VectorXd>(v.data(), v.size()));
    };
    if (!j.contains("start_position")) throw std::runtime_error("no start_position");
    r.start_position = vector("start_position");
    r.start_effort = vector("start_effort");  // absent in trials recorded before the fix
    r.start_box = vector("start_box");
    if (j.contains("effort_samples")) {
      const long long k = whole("effort_samples").get<long long>();
      if (k < 2 || k > kMaxEffortSamples)
        throw std::runtime_error("field 'effort_samples' = " + std::to_string(k) +
                                 " is outside [2, " + std::to_string(kMaxEffortSamples) + "]");
      samples = static_cast<int>(k);
    }
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(json_path + ": " + e.what());
  } catch (const std::exception& e) {  // nlohmann's parse, type and out-of-range errors
    throw std::runtime_error(json_path + ": " + e.what());
  }
  std::vector<std::string> cols;
  const std::vector<std::vector<double>> rows = ReadTable(csv_path, &cols);
  const bool wrench = cols == Header(true, true);
  const bool truth = wrench || cols == Header(true);
  if (!truth && cols != Header(false))
    throw std::runtime_error(csv_path +
                             ": header is not the trial header (time, effort_0.., box_0.., "
                             "position_0.., command_0.. [, p_true [, p_force, p_moment]])");
  const int T = static_cast<int>(rows.size());
  if (steps != T)
    throw std::runtime_error(csv_path + ": " + std::to_string(T) + " rows, trial.json says " +
                             std::to_string(steps));
  r.time.resize(T);
  r.effort.resize(T, kArmJoints);
  r.box.resize(T, kBoxNumbers);
  r.position.resize(T, kArmJoints);
  r.command.resize(T, kArmJoints);
  if (truth) r.p_true.resize(T);
  if (wrench) r.p_wrench.resize(T, 2);
  for (int t = 0; t < T; ++t) {
    int c = 0;
    r.time[t] = rows[t][c++];
    for (Eigen::MatrixXd* m : {&r.effort, &r.box, &r.position, &r.command})
      for (Eigen::Index k = 0; k < m->cols(); ++k) (*m)(t, k) = rows[t][c++];
    if (truth) r.p_true[t] = rows[t][c++];
    if (wrench) r.p_wrench.row(t) << rows[t][c], rows[t][c + 1];
  }
  if (samples > 1) {
    const std::string samples_path = dir + "/effort_samples.csv";
    std::vector<std::string> header;
    const std::vector<std::vector<double>> sampled = ReadTable(samples_path, &header);
    if (header != SampleHeader(samples))
      throw std::runtime_error(samples_path + ": header is not e1_0 .. e" +
                               std::to_string(samples) + "_13 (trial.json: effort_samples " +
                               std::to_string(samples) + ")");
    if (static_cast<int>(sampled.size()) != T)
      throw std::runtime_error(samples_path + ": " + std::to_string(sampled.size()) +
                               " rows, trial.csv has " + std::to_string(T));
    r.sampled_effort.resize(T, kArmJoints * samples);
    for (int t = 0; t < T; ++t)
      for (Eigen::Index c = 0; c < r.sampled_effort.cols(); ++c)
        r.sampled_effort(t, c) = sampled[t][c];
  }
  try {
    r.Validate();
  } catch (const std::invalid_argument& e) {
    // A problem of the samples is one of their file (they were read apart from trial.csv).
    const std::string what = e.what();
    const bool samples_file = what.find("sampled_effort") != std::string::npos;
    throw std::runtime_error((samples_file ? dir + "/effort_samples.csv" : dir) + ": " + what);
  }
  // A folder named as a trial holds that trial: `trial: 7` in <object>_t000 moved it between
  // the trained and the held-out trials (hostile input).
  const std::string name = std::filesystem::path(dir).lexically_normal().filename().string();
  const size_t t_at = name.rfind("_t");
  if (t_at != std::string::npos && name.size() == t_at + 5 &&
      name.find_first_not_of("0123456789", t_at + 2) == std::string::npos &&
      name != TrialFolder(r.object, r.trial))
    throw std::runtime_error(json_path + ": object '" + r.object + "', trial " +
                             std::to_string(r.trial) + " in a folder named " + name +
                             " (expected " + TrialFolder(r.object, r.trial) + ")");
  return r;
}

core::Episode ToEpisode(const TrialRecord& r, const std::vector<double>& p, EpisodeU u) {
  r.Validate();
  const int T = r.length();
  if (static_cast<int>(p.size()) != T)
    throw std::invalid_argument("ToEpisode: " + std::to_string(p.size()) + " labels for " +
                                std::to_string(T) + " steps of " + r.object);
  if (r.start_effort.size() != kArmJoints || r.start_box.size() != kBoxNumbers)
    throw std::invalid_argument("ToEpisode: trial " + r.object + " " + std::to_string(r.trial) +
                                " has no start state (start_effort, start_box): it was "
                                "recorded before they were; collect it again");
  const core::Layout layout = core::Layout::Washing();
  core::Episode e;
  e.x.resize(T, layout.dim());
  for (int t = 0; t < T; ++t) {
    if (!(p[t] >= 0 && p[t] <= 1))
      throw std::invalid_argument("ToEpisode: label " + Format(p[t]) + " at step " +
                                  std::to_string(t) + " is outside [0, 1]");
    auto row = e.x.row(t);
    if (t == 0) {
      row.segment(layout.s_robot().begin, kArmJoints) = r.start_effort.transpose();
      row.segment(layout.s_obj().begin, kBoxNumbers) = r.start_box.transpose();
    } else {
      row.segment(layout.s_robot().begin, kArmJoints) = r.effort.row(t - 1);
      row.segment(layout.s_obj().begin, kBoxNumbers) = r.box.row(t - 1);
    }
    row.segment(layout.u().begin, kArmJoints) =
        u == EpisodeU::kMeasured ? r.position.row(t) : r.command.row(t);
    row[layout.p_index()] = p[t];
  }
  e.task = ToString(r.phase);
  e.object = r.object;
  e.seed = static_cast<long long>(r.seed);
  e.outcome = r.outcome;
  e.extra["trial"] = std::to_string(r.trial);
  e.extra["person"] = r.person ? "on" : "off";
  return e;
}

bool CollectOptions::IsValid(std::string* error) const {
  std::string m;
  if (phase == WashPhase::kIdle)
    m = "phase must be rinse or scrub";
  else if (objects.empty())
    m = "objects is empty";
  else if (trials < 1 || trials > 999)
    m = "trials = " + std::to_string(trials) + " is outside [1, 999]";
  else if (first_seed > (1ull << 53))
    m = "first_seed = " + std::to_string(first_seed) + " is above 2^53";
  else if (effort_samples < 1 || effort_samples > kMaxEffortSamples)
    m = "effort_samples = " + std::to_string(effort_samples) + " is outside [1, " +
        std::to_string(kMaxEffortSamples) + "]";
  for (const std::string& o : objects)
    if (m.empty() && (o.empty() || o.find_first_of("/\\ ,") != std::string::npos))
      m = "object name '" + o + "' is empty or not a plain name";
  if (m.empty()) return true;
  if (error) *error = m;
  return false;
}

unsigned long long TrialSeed(unsigned long long first_seed, int trial) {
  return first_seed + static_cast<unsigned long long>(trial);
}

CollectSummary Collect(const TrialRunner& runner, const CollectOptions& o, const std::string& dir,
                       std::ostream* progress) {
  std::string error;
  if (!o.IsValid(&error)) throw std::invalid_argument("collect: " + error);
  if (dir.empty()) throw std::invalid_argument("collect: the output folder is empty");
  fs::create_directories(dir);
  const auto t0 = std::chrono::steady_clock::now();
  CollectSummary s;
  const int total = static_cast<int>(o.objects.size()) * o.trials;
  int n = 0;
  for (const std::string& object : o.objects) {
    for (int k = 0; k < o.trials; ++k) {
      ++n;
      const std::string trial_dir = dir + "/" + TrialFolder(object, k);
      if (TrialDone(trial_dir)) {
        const TrialRecord done = LoadTrial(trial_dir);  // a corrupt one is an error, not redone
        if (done.phase != o.phase || done.person != o.person || done.object != object ||
            done.seed != TrialSeed(o.first_seed, k) || done.effort_samples() != o.effort_samples) {
          throw std::runtime_error(trial_dir + ": holds a trial of another collection (phase " +
                                   ToString(done.phase) + ", seed " + std::to_string(done.seed) +
                                   ", " + std::to_string(done.effort_samples()) +
                                   " effort samples per step); use a new folder");
        }
        ++s.trials_resumed;
        if (done.outcome == "dropped") ++s.trials_dropped;
        continue;
      }
      const auto t1 = std::chrono::steady_clock::now();
      TrialRecord r = runner(o.phase, object, k, TrialSeed(o.first_seed, k), o.person);
      r.phase = o.phase;
      r.object = object;
      r.trial = k;
      r.seed = TrialSeed(o.first_seed, k);
      r.person = o.person;
      SaveTrial(r, trial_dir);
      ++s.trials_run;
      if (r.outcome == "dropped") ++s.trials_dropped;
      if (progress) {
        double share = 0;
        for (double p : r.p_true) share += p;
        *progress << "collect " << ToString(o.phase) << (o.person ? "" : " (person off)") << " ["
                  << n << "/" << total << "] " << object << " trial " << k << " seed " << r.seed
                  << ": " << r.outcome;
        if (!r.p_true.empty()) *progress << ", assisted " << share / r.length();
        *progress << ", "
                  << std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count()
                  << " s\n"
                  << std::flush;
      }
    }
  }
  s.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s;
}

std::vector<TrialRecord> LoadTrials(const std::string& dir) {
  std::vector<std::string> folders;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": not a folder of trials");
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_directory() && TrialDone(entry.path().string()))
      folders.push_back(entry.path().string());
  std::sort(folders.begin(), folders.end());
  std::vector<TrialRecord> out;
  for (const std::string& f : folders) out.push_back(LoadTrial(f));
  return out;
}

bool KeepForTraining(const TrialRecord& trial) {
  return trial.outcome == "ok" || trial.outcome == "failed";
}

}  // namespace assistopt::robot::washing
