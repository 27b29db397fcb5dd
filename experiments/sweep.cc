#include "experiments/sweep.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/atomic_file.h"
#include "core/intervals.h"
#include "core/model.h"
#include "core/trainer.h"
#include "experiments/config_section.h"
#include "experiments/plot_script.h"
#include "experiments/run_record.h"
#include "toy2d/collect.h"

namespace assistopt::experiments {

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

const std::set<std::string> kConditions = {"no_bp", "bp_u", "bp_p", "bp_up"};
// Keys the sweep owns: the seed ranges and the training seeds.
const std::set<std::string> kReservedKeys = {"collection.first_seed", "collection.max_attempts",
                                             "collection.datasets",   "evaluation.first_seed",
                                             "evaluation.episodes",   "training.seeds",
                                             "evaluation.threads"};

// YAML -> JSON with every scalar as its text: objects are sorted, so the dump is canonical.
nlohmann::json YamlToJson(const YAML::Node& n) {
  if (!n || n.IsNull()) return nullptr;
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) {
    nlohmann::json a = nlohmann::json::array();
    for (const auto& e : n) a.push_back(YamlToJson(e));
    return a;
  }
  nlohmann::json o = nlohmann::json::object();
  for (const auto& kv : n) o[kv.first.as<std::string>()] = YamlToJson(kv.second);
  return o;
}

std::vector<std::string> SplitKey(const std::string& key) {
  std::vector<std::string> parts;
  std::stringstream ss(key);
  std::string p;
  while (std::getline(ss, p, '.')) parts.push_back(p);
  return parts;
}

void SetPath(YAML::Node node, const std::vector<std::string>& parts, size_t i,
             const YAML::Node& value) {
  if (i + 1 == parts.size()) {
    node[parts[i]] = value;
    return;
  }
  if (!node[parts[i]] || !node[parts[i]].IsMap()) node[parts[i]] = YAML::Node(YAML::NodeType::Map);
  SetPath(node[parts[i]], parts, i + 1, value);
}

void Override(YAML::Node root, const std::string& key, const std::string& value) {
  const auto parts = SplitKey(key);
  if (parts.empty() ||
      std::any_of(parts.begin(), parts.end(), [](const std::string& p) { return p.empty(); })) {
    throw std::runtime_error("bad config key '" + key + "'");
  }
  SetPath(root, parts, 0, YAML::Load(value));
}

std::string Emit(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

[[noreturn]] void Fail(const std::string& file, const std::string& key, const std::string& why) {
  throw std::runtime_error(file + ": " + key + ": " + why);
}

void CheckKeys(const YAML::Node& n, const std::string& file, const std::string& where,
               const std::set<std::string>& known) {
  if (!n) return;
  if (!n.IsMap()) Fail(file, where, "must be a map");
  for (const auto& kv : n) {
    const std::string k = kv.first.as<std::string>();
    if (!known.count(k)) {
      std::string list;
      for (const auto& s : known) list += (list.empty() ? "" : ", ") + s;
      Fail(file, where.empty() ? k : where + "." + k, "unknown key (known here: " + list + ")");
    }
  }
}

std::vector<std::pair<std::string, std::string>> ReadOverrides(const YAML::Node& n,
                                                               const std::string& file,
                                                               const std::string& where) {
  std::vector<std::pair<std::string, std::string>> out;
  if (!n) return out;
  if (!n.IsMap()) Fail(file, where, "must be a map of dotted config keys to values");
  for (const auto& kv : n) out.emplace_back(kv.first.as<std::string>(), Emit(kv.second));
  return out;
}

SeedRange ReadRange(const YAML::Node& n, const std::string& file, const std::string& where,
                    const char* count_key, SeedRange fallback) {
  if (!n) return fallback;
  CheckKeys(n, file, where, {"first", count_key});
  SeedRange r = fallback;
  try {
    if (n["first"]) r.first = n["first"].as<long long>();
    if (n[count_key]) r.count = n[count_key].as<long long>();
  } catch (const YAML::Exception& e) {
    Fail(file, where, std::string("bad value: ") + e.what());
  }
  return r;
}

bool Overlap(const SeedRange& a, const SeedRange& b) {
  return a.first < b.end() && b.first < a.end();
}

std::string RangeText(const SeedRange& r) {
  return "[" + std::to_string(r.first) + ", " + std::to_string(r.end()) + ")";
}

// Runs fn(0..n-1) on `jobs` threads; rethrows the first error.
void ParallelFor(int n, int jobs, const std::function<void(int)>& fn) {
  std::atomic<int> next{0};
  std::vector<std::exception_ptr> errors(std::max(1, jobs));
  auto work = [&](int w) {
    try {
      for (int i = next++; i < n; i = next++) fn(i);
    } catch (...) {
      errors[w] = std::current_exception();
      next = n;  // stop handing out work
    }
  };
  std::vector<std::thread> pool;
  const int workers = std::max(1, std::min(jobs, n));
  for (int w = 1; w < workers; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  for (auto& e : errors) {
    if (e) std::rethrow_exception(e);
  }
}

// Every worker takes the next point; solvers that are not re-entrant (Ipopt) serialise
// themselves inside their adapter.
void RunScheduled(const std::vector<const SweepPoint*>& todo, int jobs,
                  const std::function<void(const SweepPoint&)>& fn) {
  std::atomic<size_t> next{0};
  const int workers = std::max(1, std::min<int>(jobs, static_cast<int>(todo.size())));
  ParallelFor(workers, workers, [&](int w) {
    (void)w;
    for (size_t i = next++; i < todo.size(); i = next++) fn(*todo[i]);
  });
}

}  // namespace

bool SweepConfig::IsValid(std::string* error) const {
  auto fail = [&](const std::string& why) {
    if (error) *error = why;
    return false;
  };
  if (collection.count <= 0 || validation.count <= 0 || test.count <= 0) {
    return fail("seeds: every range needs a positive count/episodes");
  }
  if (datasets < 1 || datasets > 100)
    return fail("seeds.datasets must be in [1, 100], got " + std::to_string(datasets));
  const SeedRange all_collections = collection_seeds();
  const std::array<std::pair<const char*, const SeedRange*>, 3> ranges = {
      {{"collection", &all_collections}, {"validation", &validation}, {"test", &test}}};
  for (size_t i = 0; i < ranges.size(); ++i) {
    for (size_t j = i + 1; j < ranges.size(); ++j) {
      if (Overlap(*ranges[i].second, *ranges[j].second)) {
        return fail(std::string("seeds: the ") + ranges[i].first + " seeds " +
                    RangeText(*ranges[i].second) + " overlap the " + ranges[j].first + " seeds " +
                    RangeText(*ranges[j].second));
      }
    }
  }
  if (training_seeds.empty()) return fail("training_seeds must not be empty");
  if (jobs < 1) return fail("jobs must be >= 1");
  if (methods.empty()) return fail("methods must not be empty");
  std::set<std::string> names;
  for (const SweepMethod& m : methods) {
    if (m.name.empty()) return fail("every method needs a name");
    if (!names.insert(m.name).second) return fail("method name '" + m.name + "' is used twice");
    if (m.validation_episodes < 0 || m.test_episodes < 0)
      return fail("method " + m.name + ": episodes must be >= 0");
    if (!kConditions.count(m.condition)) {
      return fail("method " + m.name + ": condition must be no_bp, bp_u, bp_p or bp_up, got '" +
                  m.condition + "'");
    }
    auto reserved = [&](const std::string& k) { return kReservedKeys.count(k) > 0; };
    for (const auto& [k, v] : m.set) {
      if (reserved(k))
        return fail("method " + m.name + ": '" + k + "' is set by the sweep's seeds");
    }
    for (const auto& [k, values] : m.grid) {
      if (reserved(k))
        return fail("method " + m.name + ": '" + k + "' is set by the sweep's seeds");
      if (values.empty()) return fail("method " + m.name + ": grid axis '" + k + "' has no values");
    }
  }
  return true;
}

SweepConfig LoadSweepConfig(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(path + ": cannot open the sweep file");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": not valid YAML: " + e.what());
  }
  RejectDuplicateKeys(root, path, "", /*recursive=*/true);
  CheckKeys(root, path, "", {"base", "seeds", "training_seeds", "jobs", "methods"});
  SweepConfig c;
  c.file = path;
  if (root["base"]) {
    const std::filesystem::path base =
        std::filesystem::path(path).parent_path() / root["base"].as<std::string>();
    c.base_file = base.lexically_normal().string();
    c.base_yaml = core::ReadFile(c.base_file);
  }
  const YAML::Node seeds = root["seeds"];
  CheckKeys(seeds, path, "seeds", {"collection", "datasets", "validation", "test"});
  if (seeds) {
    try {
      if (seeds["datasets"]) c.datasets = seeds["datasets"].as<int>();
    } catch (const YAML::Exception& e) {
      Fail(path, "seeds.datasets", std::string("bad value: ") + e.what());
    }
    c.collection = ReadRange(seeds["collection"], path, "seeds.collection", "count", c.collection);
    c.validation =
        ReadRange(seeds["validation"], path, "seeds.validation", "episodes", c.validation);
    c.test = ReadRange(seeds["test"], path, "seeds.test", "episodes", c.test);
  }
  try {
    if (root["training_seeds"])
      c.training_seeds = root["training_seeds"].as<std::vector<long long>>();
    if (root["jobs"]) c.jobs = root["jobs"].as<int>();
  } catch (const YAML::Exception& e) {
    Fail(path, "training_seeds/jobs", std::string("bad value: ") + e.what());
  }
  const YAML::Node methods = root["methods"];
  if (methods && !methods.IsSequence()) Fail(path, "methods", "must be a list");
  for (size_t i = 0; methods && i < methods.size(); ++i) {
    const YAML::Node m = methods[i];
    const std::string where = "methods[" + std::to_string(i) + "]";
    CheckKeys(m, path, where, {"name", "label", "condition", "set", "grid", "episodes"});
    SweepMethod sm;
    sm.name = m["name"] ? m["name"].as<std::string>() : "";
    sm.label = m["label"] ? m["label"].as<std::string>() : sm.name;
    sm.condition = m["condition"] ? m["condition"].as<std::string>() : "";
    sm.set = ReadOverrides(m["set"], path, where + ".set");
    if (m["episodes"]) {
      CheckKeys(m["episodes"], path, where + ".episodes", {"validation", "test"});
      try {
        if (m["episodes"]["validation"])
          sm.validation_episodes = m["episodes"]["validation"].as<long long>();
        if (m["episodes"]["test"]) sm.test_episodes = m["episodes"]["test"].as<long long>();
      } catch (const YAML::Exception& e) {
        Fail(path, where + ".episodes", std::string("bad value: ") + e.what());
      }
    }
    if (m["grid"]) {
      if (!m["grid"].IsMap()) Fail(path, where + ".grid", "must be a map of dotted keys to lists");
      for (const auto& kv : m["grid"]) {
        const std::string key = kv.first.as<std::string>();
        if (!kv.second.IsSequence()) Fail(path, where + ".grid." + key, "must be a list of values");
        std::vector<std::string> values;
        for (const auto& v : kv.second) values.push_back(Emit(v));
        sm.grid.emplace_back(key, values);
      }
    }
    c.methods.push_back(sm);
  }
  std::string why;
  if (!c.IsValid(&why)) throw std::runtime_error(path + ": " + why);
  return c;
}

void MakeQuick(SweepConfig* c) {
  c->global_set = {{"collection.num_episodes", "12"},
                   {"training.epochs", "15"},
                   {"training.hidden", "16"},
                   {"training.patience", "15"}};
  c->training_seeds = {c->training_seeds.front()};
  c->validation.count = std::min<long long>(c->validation.count, 6);
  c->test.count = std::min<long long>(c->test.count, 6);
  for (SweepMethod& m : c->methods) {
    const bool slow = m.validation_episodes > 0 || m.test_episodes > 0;
    for (auto& [k, values] : m.grid) {
      if (slow) {
        values = {values.front()};
      } else if (values.size() > 2) {
        values = {values.front(), values.back()};
      }
    }
    if (slow) m.validation_episodes = m.test_episodes = 1;
  }
}

std::vector<SweepPoint> ExpandGrid(const SweepConfig& config) {
  std::string why;
  if (!config.IsValid(&why)) throw std::invalid_argument(config.file + ": " + why);
  const YAML::Node base =
      config.base_yaml.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(config.base_yaml);
  std::vector<SweepPoint> points;
  for (const SweepMethod& m : config.methods) {
    size_t total = 1;
    for (const auto& axis : m.grid) total *= axis.second.size();
    for (size_t flat = 0; flat < total; ++flat) {
      SweepPoint p;
      p.method = m.name;
      p.index = static_cast<int>(flat);
      size_t rest = flat;
      for (size_t a = m.grid.size(); a-- > 0;) {  // last axis fastest
        const auto& axis = m.grid[a];
        p.overrides.insert(p.overrides.begin(),
                           {axis.first, axis.second[rest % axis.second.size()]});
        rest /= axis.second.size();
      }
      YAML::Node root = YAML::Clone(base);
      const std::string where = config.file + ": method " + m.name;
      try {
        for (const auto& [k, v] : m.set) Override(root, k, v);
        for (const auto& [k, v] : config.global_set) Override(root, k, v);
        for (const auto& [k, v] : p.overrides) Override(root, k, v);
        Override(root, "collection.first_seed", std::to_string(config.collection.first));
        Override(root, "collection.max_attempts", std::to_string(config.collection.count));
        Override(root, "collection.datasets", std::to_string(config.datasets));
        Override(root, "evaluation.first_seed", std::to_string(config.validation.first));
        Override(root, "evaluation.episodes", std::to_string(config.validation.count));
        Override(root, "evaluation.threads", "1");
        std::string seeds = "[";
        for (size_t i = 0; i < config.training_seeds.size(); ++i) {
          seeds += (i ? ", " : "") + std::to_string(config.training_seeds[i]);
        }
        Override(root, "training.seeds", seeds + "]");
      } catch (const YAML::Exception& e) {
        throw std::runtime_error(where + ": bad override value: " + e.what());
      }
      std::ostringstream yaml;
      yaml << root;
      p.config = ParseToy2dConfig(yaml.str(), where + " point " + std::to_string(flat));
      if (p.config.selection.by_control()) {
        const SeedRange games{p.config.selection.first_seed, p.config.selection.episodes};
        if (Overlap(games, config.test) || Overlap(games, config.validation)) {
          throw std::runtime_error(where + ": training.select_first_seed: the selection games " +
                                   RangeText(games) +
                                   " overlap the sweep's validation or test seeds");
        }
      }
      p.resolved = YamlToJson(root);
      p.condition = p.config.PaperCondition(m.condition);
      p.condition.name = m.name;
      // Hashes of the parsed settings, so a key set to its default equals a key left out:
      // every field that can change a result, from the config's one field table (run-only
      // fields such as threads left out). A field added to the table changes every id and
      // model key once, on purpose: re-training beats reusing a model made without it.
      nlohmann::json settings = ToJson(p.config, /*result_only=*/true);
      if (!p.config.selection.by_control()) {  // not read when selecting on the loss
        for (const char* k : {"select_on", "select_every", "select_episodes", "select_first_seed"})
          settings["training"].erase(k);
      }
      nlohmann::json model_part = {{"game", settings["game"]},
                                   {"collection", settings["collection"]},
                                   {"training", settings["training"]}};
      model_part["training"].erase("seeds");
      model_part["collection"].erase("datasets");  // one model key per dataset, below
      // A model selected by its control score depends on the evaluation settings it was scored
      // with.
      if (p.config.selection.by_control()) model_part["evaluation"] = settings["evaluation"];
      for (int k = 0; k < p.config.datasets; ++k) {
        model_part["collection"]["first_seed"] = p.config.CollectionFor(k).first_seed;
        p.dataset_model_keys.push_back(Fnv1a64Hex(model_part.dump()));
      }
      p.model_key = p.dataset_model_keys.front();
      p.id = Fnv1a64Hex(m.name + "|" + m.condition + "|" + settings.dump());
      p.resolved = {{"settings", settings}, {"yaml", p.resolved}};
      points.push_back(std::move(p));
    }
  }
  return points;
}

namespace {

double Num(const nlohmann::json& j, const char* key, double fallback) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

// Larger is better.
std::array<double, 5> SelectionKey(const nlohmann::json& record) {
  const nlohmann::json& m = record["metrics"];
  const double steps = Num(m, "avg_steps", std::numeric_limits<double>::infinity());
  return {Num(m, "reach_and_avoid", 0), Num(m, "avoid_obstacle", 0), Num(m, "reach_goal", 0),
          std::isfinite(steps) ? -steps : -1e300, -record.value("point_index", 0.0)};
}

}  // namespace

std::vector<std::pair<std::string, std::string>> SelectOnValidation(
    const std::vector<SweepPoint>& points, const std::vector<nlohmann::json>& records) {
  std::set<std::string> ids;
  std::vector<std::string> methods;
  for (const SweepPoint& p : points) {
    ids.insert(p.id);
    if (std::find(methods.begin(), methods.end(), p.method) == methods.end())
      methods.push_back(p.method);
  }
  std::vector<std::pair<std::string, std::string>> selected;
  for (const std::string& method : methods) {
    const nlohmann::json* best = nullptr;
    for (const nlohmann::json& r : records) {
      if (r.value("split", "") != "validation" || r.value("method", "") != method) continue;
      if (!ids.count(r.value("id", ""))) continue;  // a point no longer in the grid
      if (!best || SelectionKey(r) > SelectionKey(*best)) best = &r;
    }
    if (best) selected.emplace_back(method, (*best)["id"].get<std::string>());
  }
  return selected;
}

std::vector<nlohmann::json> ReadRecords(const std::string& path) {
  std::vector<nlohmann::json> records;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    try {
      records.push_back(nlohmann::json::parse(line));
    } catch (const nlohmann::json::exception&) {
      // A line cut short by an interrupted run: that point runs again.
    }
  }
  return records;
}

namespace {

struct ModelJob {
  std::string key;
  long long seed = 0;
  const SweepPoint* point = nullptr;  // any point with this key (its config trains the model)
  int dataset = 0;                    // which of the point's datasets
  std::string path() const { return "models/" + key + "_seed" + std::to_string(seed) + ".model"; }
};

nlohmann::json TrainModel(const ModelJob& job, const std::string& out) {
  const Toy2dExperimentConfig& c = job.point->config;
  const auto t0 = Clock::now();
  toy2d::CollectionReport report;
  const toy2d::CollectionConfig collection = c.CollectionFor(job.dataset);
  const core::Dataset data = toy2d::Collect(c.game, collection, &report);
  core::TrainerOptions options = c.TrainingFor(job.seed);
  options.progress_every = 0;
  core::TrainingResult r = core::Trainer(options).Train(data);
  r.model.metadata()["training_seed"] = std::to_string(job.seed);
  r.model.metadata()["model_key"] = job.key;
  r.model.metadata()["collection_first_seed"] = std::to_string(collection.first_seed);
  core::SaveModel(r.model, out + "/" + job.path());
  nlohmann::json info = {{"model_key", job.key},
                         {"training_seed", job.seed},
                         {"file", job.path()},
                         {"collection",
                          {{"first_seed", collection.first_seed},
                           {"attempts", report.attempts},
                           {"kept", report.kept},
                           {"kept_steps", report.kept_steps},
                           {"kept_human_steps", report.kept_human_steps}}},
                         {"epochs_run", r.history.size()},
                         {"best_epoch", r.best_epoch},
                         {"best_validation_loss", r.best_validation_loss},
                         {"best_score", r.best_score},
                         {"seconds", Since(t0)}};
  core::WriteFileAtomically(out + "/" + job.path() + ".json", info.dump(2) + "\n");
  return info;
}

// The models of a run: trained once (under a lock file, so concurrent shards on a shared
// folder never train the same model twice), loaded once, shared by every evaluation.
class ModelStore {
 public:
  explicit ModelStore(std::string out) : out_(std::move(out)) {}

  // The model of `job` and its training record: from memory, from the cache folder, or
  // trained now. Thread-safe; a model being trained by another thread or process is
  // waited for.
  std::pair<const core::AutoregressiveModel*, const nlohmann::json*> Get(const ModelJob& job) {
    const std::string key = job.path();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = models_.find(key);
      if (it != models_.end()) return {&it->second, &info_.at(key)};
    }
    const std::string file = out_ + "/" + key;
    nlohmann::json info;
    bool trained_now = false;
    {
      const FileLock lock(file + ".lock");
      if (std::filesystem::exists(file) && std::filesystem::exists(file + ".json")) {
        info = nlohmann::json::parse(core::ReadFile(file + ".json"));
      } else {
        std::fprintf(stderr, "sweep: training model %s seed %lld ...\n", job.key.c_str(), job.seed);
        info = TrainModel(job, out_);
        trained_now = true;
      }
    }
    core::AutoregressiveModel m = core::LoadModel(file, core::Layout::Toy2d());
    std::lock_guard<std::mutex> lock(mutex_);
    if (trained_now) ++trained_;
    info_.emplace(key, std::move(info));
    auto [it, inserted] = models_.emplace(key, std::move(m));
    (void)inserted;  // another thread loaded it meanwhile: the same file
    return {&it->second, &info_.at(key)};
  }

  int trained() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return trained_;
  }

 private:
  std::string out_;
  mutable std::mutex mutex_;
  std::map<std::string, core::AutoregressiveModel> models_;
  std::map<std::string, nlohmann::json> info_;
  int trained_ = 0;
};

const std::map<std::string, std::array<double, 3>> kPaper = {{"no_bp", {0.88, 0.55, 54}},
                                                             {"bp_u", {1.00, 0.62, 48}},
                                                             {"bp_p", {0.76, 0.50, 147}},
                                                             {"bp_up", {0.98, 0.90, 74}}};

std::string Pct(const nlohmann::json& m, const std::string& key) {
  char b[48];
  const auto& ci = m[key + "_ci95"];
  std::snprintf(b, sizeof(b), "%.0f%% [%.0f, %.0f]", 100 * m[key].get<double>(),
                100 * ci[0].get<double>(), 100 * ci[1].get<double>());
  return b;
}
std::string Steps(const nlohmann::json& m) {
  if (!m["avg_steps"].is_number() || !std::isfinite(m["avg_steps"].get<double>())) return "–";
  char b[48];
  std::snprintf(b, sizeof(b), "%.1f [%.1f, %.1f]", m["avg_steps"].get<double>(),
                m["avg_steps_ci95"][0].get<double>(), m["avg_steps_ci95"][1].get<double>());
  return b;
}
std::string Fmt(const char* f, double v) {
  char b[48];
  std::snprintf(b, sizeof(b), f, v);
  return b;
}
std::string OverridesText(const nlohmann::json& overrides) {
  std::string s;
  for (const auto& [k, v] : overrides.items()) {
    std::string key = k;
    for (const char* prefix :
         {"evaluation.solver_options.", "evaluation.", "collection.initial.", "collection."}) {
      if (key.rfind(prefix, 0) == 0) {
        key = key.substr(std::string(prefix).size());
        break;
      }
    }
    s += (s.empty() ? "" : ", ") + key + "=" + v.get<std::string>();
  }
  return s.empty() ? "(base)" : s;
}

}  // namespace

std::string SweepPlanHash(const SweepConfig& config, const std::vector<SweepPoint>& points) {
  std::vector<std::string> ids;
  for (const SweepPoint& p : points) ids.push_back(p.id);
  std::vector<long long> caps = {config.validation.first, config.validation.count,
                                 config.test.first, config.test.count};
  for (const SweepMethod& m : config.methods) {
    caps.push_back(m.validation_episodes);
    caps.push_back(m.test_episodes);
  }
  return PlanHash(ids, config.training_seeds, caps);
}

namespace {
nlohmann::json RunPlan(const SweepConfig& config, const std::vector<SweepPoint>& points,
                       const SweepOptions& options);
}  // namespace

nlohmann::json MergeSweep(const SweepConfig& config, const SweepOptions& options,
                          const std::vector<std::string>& shard_dirs) {
  if (!options.shard.whole())
    throw std::invalid_argument("sweep merge: --shard does not apply to a merge");
  const std::string& out = options.out;
  std::filesystem::create_directories(out + "/models");
  const std::vector<SweepPoint> points = ExpandGrid(config);
  const std::string plan = SweepPlanHash(config, points);
  int duplicates = 0;
  const std::vector<nlohmann::json> merged = MergeShardRecords(out, shard_dirs, plan, &duplicates);
  // Models trained in other folders (shards without a shared folder): copied in, atomically.
  for (const std::string& d : shard_dirs) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(d + "/models", ec)) {
      const std::string name = e.path().filename().string();
      if (!e.is_regular_file() || name.size() < 5 || name.compare(name.size() - 5, 5, ".lock") == 0)
        continue;
      const std::string target = out + "/models/" + name;
      if (!std::filesystem::exists(target))
        core::WriteFileAtomically(target, core::ReadFile(e.path().string()));
    }
  }
  std::string text;
  for (const auto& r : merged) text += r.dump() + "\n";
  core::WriteFileAtomically(out + "/records.jsonl", text);
  std::fprintf(stderr, "sweep merge: %zu records (%d repeats dropped) into %s/records.jsonl\n",
               merged.size(), duplicates, out.c_str());
  return RunPlan(config, points, options);
}

nlohmann::json RunSweep(const SweepConfig& config, const SweepOptions& options) {
  return RunPlan(config, ExpandGrid(config), options);
}

namespace {
// RunSweep on an expanded plan (a merge has expanded it already).
nlohmann::json RunPlan(const SweepConfig& config, const std::vector<SweepPoint>& points,
                       const SweepOptions& options) {
  const auto t0 = Clock::now();
  const std::string& out = options.out;
  std::filesystem::create_directories(out + "/models");
  const ShardSpec& shard = options.shard;
  const std::string plan = SweepPlanHash(config, points);
  // A shard appends to its own file; the whole plan to records.jsonl.
  const std::string records_path =
      shard.whole() ? out + "/records.jsonl" : ShardRecordsPath(out, shard);
  std::vector<nlohmann::json> records = ReadRecords(records_path);
  if (std::filesystem::exists(records_path) && std::filesystem::file_size(records_path) > 0) {
    const std::string text = core::ReadFile(records_path);
    if (text.back() != '\n')
      std::ofstream(records_path, std::ios::app) << "\n";  // after a torn line
  }
  std::set<std::string> done;
  for (const auto& r : records) done.insert(r.value("id", "") + "/" + r.value("split", ""));
  if (!shard.whole()) {
    // What any process recorded in this folder is done (a resubmitted shard, a shard of
    // another N, a finished single-process run).
    std::vector<std::string> files = ShardRecordFiles(out);
    files.push_back(out + "/records.jsonl");
    for (const std::string& f : files) {
      if (f == records_path) continue;
      for (const auto& r : ReadRecords(f))
        done.insert(r.value("id", "") + "/" + r.value("split", ""));
    }
  }
  std::map<std::string, const SweepPoint*> by_id;
  for (const SweepPoint& p : points) by_id[p.id] = &p;
  std::fprintf(stderr, "sweep: %zu points in %zu methods, %zu records already in %s\n",
               points.size(), config.methods.size(), records.size(), records_path.c_str());

  // 1. Models: one per distinct data/training setting and training seed.
  std::vector<ModelJob> jobs;
  std::set<std::string> seen;
  for (const SweepPoint& p : points) {
    for (int k = 0; k < p.config.datasets; ++k) {
      for (long long s : config.training_seeds) {
        ModelJob j{p.dataset_model_keys[k], s, &p, k};
        if (seen.insert(j.path()).second) jobs.push_back(j);
      }
    }
  }
  // A shard trains its share of the models first (model job i for i % N == K); the
  // models of other shards' shares are trained or waited for when a point needs them.
  std::vector<ModelJob> own_jobs;
  for (size_t i = 0; i < jobs.size(); ++i)
    if (shard.Owns(i)) own_jobs.push_back(jobs[i]);
  ModelStore store(out);
  std::mutex mutex;
  const auto t_models = Clock::now();
  ParallelFor(static_cast<int>(own_jobs.size()), config.jobs,
              [&](int i) { store.Get(own_jobs[i]); });
  const double model_seconds = Since(t_models);
  std::fprintf(stderr, "sweep: %zu models (%d trained) in %.0f s\n", own_jobs.size(),
               store.trained(), model_seconds);

  const nlohmann::json run = RunRecord(options.seed, nlohmann::json::object());
  auto evaluate = [&](const SweepPoint& p, const std::string& split) {
    const SweepMethod& method =
        *std::find_if(config.methods.begin(), config.methods.end(),
                      [&](const SweepMethod& m) { return m.name == p.method; });
    SeedRange range = split == "test" ? config.test : config.validation;
    const long long cap = split == "test" ? method.test_episodes : method.validation_episodes;
    if (cap > 0) range.count = std::min(range.count, cap);
    const auto t_point = Clock::now();
    std::vector<ConditionResult> parts;
    nlohmann::json per_seed = nlohmann::json::array(), used = nlohmann::json::array();
    nlohmann::json per_dataset = nlohmann::json::array();
    std::vector<double> dataset_rates;
    for (int k = 0; k < p.config.datasets; ++k) {
      std::vector<const core::AutoregressiveModel*> dataset_models;
      for (long long s : config.training_seeds) {
        const auto [model, info] = store.Get(ModelJob{p.dataset_model_keys[k], s, &p, k});
        used.push_back(*info);
        dataset_models.push_back(model);
      }
      std::vector<ConditionResult> dataset_parts;
      const auto controllers = DatasetControllers(dataset_models, p.config.ensemble);
      for (size_t i = 0; i < controllers.size(); ++i) {
        dataset_parts.push_back(Evaluate(controllers[i], p.config, p.condition,
                                         static_cast<int>(range.count), range.first));
        if (p.config.ensemble) continue;  // one controller of all seeds: no per-seed row
        nlohmann::json m = MetricsJson(dataset_parts.back());
        m["training_seed"] = config.training_seeds[i];
        m["dataset"] = k;
        per_seed.push_back(m);
      }
      const ConditionResult in_dataset = Pool(dataset_parts);
      nlohmann::json m = MetricsJson(in_dataset);
      m["dataset"] = k;
      m["collection_first_seed"] = p.config.CollectionFor(k).first_seed;
      per_dataset.push_back(m);
      dataset_rates.push_back(in_dataset.metrics.reach_and_avoid_rate);
      parts.insert(parts.end(), dataset_parts.begin(), dataset_parts.end());
    }
    const core::Spread spread = core::SpreadOf(dataset_rates);
    nlohmann::json metrics = MetricsJson(Pool(parts));
    metrics["between_datasets"] = {
        {"datasets", spread.groups},
        {"reach_and_avoid_mean", spread.mean},
        {"reach_and_avoid_mean_ci95", {spread.mean_ci.lower, spread.mean_ci.upper}},
        {"reach_and_avoid_min", spread.min},
        {"reach_and_avoid_max", spread.max}};
    nlohmann::json overrides = nlohmann::json::object();
    for (const auto& [k, v] : p.overrides) overrides[k] = v;
    nlohmann::json set = nlohmann::json::object();
    for (const auto& [k, v] : method.set) set[k] = v;
    for (const auto& [k, v] : config.global_set) set[k] = v;
    nlohmann::json record = {{"id", p.id},
                             {"split", split},
                             {"plan", plan},
                             {"method", p.method},
                             {"label", method.label},
                             {"condition", method.condition},
                             {"point_index", p.index},
                             {"overrides", overrides},
                             {"set", set},
                             {"seeds", {{"first", range.first}, {"episodes", range.count}}},
                             {"training_seeds", config.training_seeds},
                             {"model_key", p.model_key},
                             {"models", used},
                             {"metrics", metrics},
                             {"per_training_seed", per_seed},
                             {"per_dataset", per_dataset},
                             {"seconds", Since(t_point)},
                             {"sweep_file", config.file},
                             {"base_file", config.base_file},
                             {"git", run["git"]},
                             {"host", run["host"]},
                             {"cpu", run["cpu"]},
                             {"compiler", run["compiler"]},
                             {"finished_utc", RunRecord(0, nullptr)["started_utc"]},
                             {"resolved_config", p.resolved}};
    std::lock_guard<std::mutex> lock(mutex);
    std::ofstream f(records_path, std::ios::app);
    f << record.dump() << "\n";
    f.flush();
    if (!f) throw std::runtime_error(records_path + ": cannot append a record");
    records.push_back(record);
    done.insert(p.id + "/" + split);
    const auto& m = record["metrics"];
    std::fprintf(stderr, "sweep: %-7s %s #%d %s: reach %.2f avoid %.2f r&a %.2f (%.1f s)\n",
                 split.c_str(), p.method.c_str(), p.index, OverridesText(overrides).c_str(),
                 m["reach_goal"].get<double>(), m["avoid_obstacle"].get<double>(),
                 m["reach_and_avoid"].get<double>(), record["seconds"].get<double>());
  };

  // 2. Every point on the validation seeds. Ipopt points run one at a time on
  // one worker (MUMPS is not re-entrant) while the others take the rest.
  std::vector<const SweepPoint*> todo;
  size_t owned = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!shard.Owns(i)) continue;
    ++owned;
    if (!done.count(points[i].id + "/validation")) todo.push_back(&points[i]);
  }
  const auto t_validation = Clock::now();
  const size_t skipped = owned - todo.size();
  RunScheduled(todo, config.jobs, [&](const SweepPoint& p) { evaluate(p, "validation"); });
  const double validation_seconds = Since(t_validation);
  if (!shard.whole()) {
    // The test evaluations need every shard's validation records: `sweep merge` runs them.
    const int trained = store.trained();
    std::fprintf(
        stderr,
        "sweep: shard %s: %zu of %zu points evaluated (%zu already recorded), %d models trained, "
        "%.0f s\n",
        shard.Name().c_str(), todo.size(), owned, skipped, trained, Since(t0));
    return {{"shard", shard.Name()},
            {"plan", plan},
            {"points", owned},
            {"validation_evaluated", todo.size()},
            {"validation_skipped", skipped},
            {"models", own_jobs.size()},
            {"models_trained", trained},
            {"records", records_path},
            {"seconds", Since(t0)}};
  }

  // 3. Selection on validation only, then the selected points on the test seeds.
  const auto selected = SelectOnValidation(points, records);
  std::vector<const SweepPoint*> test_todo;
  for (const auto& [method, id] : selected) {
    if (!done.count(id + "/test")) test_todo.push_back(by_id.at(id));
  }
  const auto t_test = Clock::now();
  RunScheduled(test_todo, config.jobs, [&](const SweepPoint& p) { evaluate(p, "test"); });
  const double test_seconds = Since(t_test);

  // 4. The report.
  std::map<std::string, const nlohmann::json*> latest;  // id/split -> record
  for (const auto& r : records) latest[r.value("id", "") + "/" + r.value("split", "")] = &r;
  std::map<std::string, std::string> selected_id(selected.begin(), selected.end());
  nlohmann::json methods_json = nlohmann::json::array();
  for (const SweepMethod& m : config.methods) {
    nlohmann::json mj = {{"name", m.name},
                         {"label", m.label},
                         {"condition", m.condition},
                         {"grid_axes", static_cast<int>(m.grid.size())}};
    nlohmann::json set = nlohmann::json::object();
    for (const auto& [k, v] : m.set) set[k] = v;
    mj["set"] = set;
    mj["episodes_per_model"] = {
        {"validation", m.validation_episodes > 0
                           ? std::min(m.validation_episodes, config.validation.count)
                           : config.validation.count},
        {"test",
         m.test_episodes > 0 ? std::min(m.test_episodes, config.test.count) : config.test.count}};
    nlohmann::json grid = nlohmann::json::object();
    for (const auto& [k, v] : m.grid) grid[k] = v;
    mj["grid"] = grid;
    mj["points"] = nlohmann::json::array();
    for (const SweepPoint& p : points) {
      if (p.method != m.name) continue;
      nlohmann::json pj = {{"id", p.id}, {"index", p.index}, {"model_key", p.model_key}};
      nlohmann::json o = nlohmann::json::object();
      for (const auto& [k, v] : p.overrides) o[k] = v;
      pj["overrides"] = o;
      auto it = latest.find(p.id + "/validation");
      pj["validation"] = it != latest.end() ? (*it->second)["metrics"] : nlohmann::json();
      mj["points"].push_back(pj);
      if (selected_id.count(m.name) && selected_id[m.name] == p.id) {
        nlohmann::json sj = pj;
        auto t = latest.find(p.id + "/test");
        sj["test"] = t != latest.end() ? (*t->second)["metrics"] : nlohmann::json();
        mj["selected"] = sj;
      }
    }
    methods_json.push_back(mj);
  }
  nlohmann::json json = run;
  json.erase("config");
  json["sweep_file"] = config.file;
  json["base_file"] = config.base_file;
  json["seeds"] = {
      {"collection", {{"first", config.collection.first}, {"count", config.collection.count}}},
      {"datasets", config.datasets},
      {"validation", {{"first", config.validation.first}, {"episodes", config.validation.count}}},
      {"test", {{"first", config.test.first}, {"episodes", config.test.count}}}};
  json["training_seeds"] = config.training_seeds;
  json["global_set"] = nlohmann::json::object();
  for (const auto& [k, v] : config.global_set) json["global_set"][k] = v;
  json["paper"] = nlohmann::json::object();
  for (const auto& [c, v] : kPaper)
    json["paper"][c] = {{"reach_goal", v[0]}, {"avoid_obstacle", v[1]}, {"avg_steps", v[2]}};
  json["selection"] =
      "per method, the point with the highest reach-and-avoid on the validation seeds "
      "(ties: avoid, reach, fewer steps, earlier point); test seeds only report it";
  json["methods"] = methods_json;
  json["run"] = {{"points", points.size()},
                 {"validation_evaluated", todo.size()},
                 {"validation_skipped", skipped},
                 {"test_evaluated", test_todo.size()},
                 {"models", jobs.size()},
                 {"models_trained", store.trained()},
                 {"model_seconds", model_seconds},
                 {"validation_seconds", validation_seconds},
                 {"test_seconds", test_seconds},
                 {"seconds", Since(t0)},
                 {"jobs", config.jobs}};
  if (!options.write_report) return json;

  std::ostringstream md;
  md << "# The reach/avoid trade-off on the toy game (issue 7)\n\n"
     << "Generated by `assistopt sweep --config " << config.file << "` (git "
     << run["git"].get<std::string>() << ", " << run["cpu"].get<std::string>() << ", "
     << config.jobs << " jobs). This invocation: " << points.size() << " points, " << todo.size()
     << " evaluated on validation (" << skipped << " already recorded), " << test_todo.size()
     << " on test, " << store.trained() << " of " << jobs.size() << " models trained, "
     << static_cast<int>(Since(t0)) << " s.\n\n"
     << "Seeds: collection " << RangeText(config.collection_seeds()) << ", validation "
     << RangeText(config.validation) << ", test " << RangeText(config.test)
     << " (disjoint; checked). Each point is pooled over "
     << (config.datasets > 1
             ? std::to_string(config.datasets) + " independent datasets (dataset k: games from " +
                   std::to_string(config.collection.first) + " + k × " +
                   std::to_string(config.collection.count) + ") × "
             : std::string())
     << config.training_seeds.size()
     << " training seed(s) (one model each, or one ensemble per dataset where "
     << "`ensemble=true`); " << config.validation.count << " validation and " << config.test.count
     << " test episodes per model. Each method's point is selected on validation (highest "
        "reach-and-avoid; ties: "
        "avoid, reach, fewer steps) and reported on test. 95% Wilson intervals; steps: mean over "
        "episodes that "
        "reached the goal, 95% t-interval. `grad cos` / `grad away`: on steps with clearance < "
     << Fmt("%.0f", points.front().config.diagnostic_clearance)
     << " to the obstacle, the mean cosine between -grad_u p_pred (at the executed u) and the "
        "direction away from "
        "the obstacle, and the share of those steps with cosine > 0 (chance: 0 and 50%).\n\n";
  if (!config.global_set.empty())
    md << "Overrides on every point (--quick): `" << json["global_set"].dump() << "`.\n\n";
  // Several datasets: a column with the spread of reach-and-avoid between them.
  const bool spread_column = config.datasets > 1;
  auto spread_cell = [&](const nlohmann::json& m) -> std::string {
    if (!spread_column) return "";
    if (!m.contains("between_datasets")) return " – |";
    const auto& b = m["between_datasets"];
    return Fmt(" %.0f", 100 * b["reach_and_avoid_min"].get<double>()) +
           Fmt("–%.0f%% |", 100 * b["reach_and_avoid_max"].get<double>());
  };
  const std::string spread_head = spread_column ? " datasets min–max |" : "";
  const std::string spread_rule = spread_column ? "---|" : "";
  md << "## Headline: each method's selected point on the test seeds\n\n"
     << "| method | selected point (validation) | val. reach and avoid | reach | avoid | reach and "
        "avoid |"
     << spread_head << " steps | ms / step | grad cos | grad away |\n|---|---|---|---|---|---|"
     << spread_rule << "---|---|---|---|\n";
  for (const auto& mj : methods_json) {
    if (!mj.contains("selected") || !mj["selected"]["test"].is_object()) continue;
    const auto& s = mj["selected"];
    const auto& t = s["test"];
    md << "| " << mj["label"].get<std::string>() << " | " << OverridesText(s["overrides"]) << " | "
       << Fmt("%.0f%%", 100 * s["validation"]["reach_and_avoid"].get<double>()) << " | "
       << Pct(t, "reach_goal") << " | " << Pct(t, "avoid_obstacle") << " | **"
       << Pct(t, "reach_and_avoid") << "** |" << spread_cell(t) << " " << Steps(t) << " | "
       << Fmt("%.4f", t["control_ms_per_step"].get<double>()) << " | "
       << Fmt("%.2f", t["grad_p_away"]["mean_cosine"].get<double>()) << " | "
       << Fmt("%.0f%%", 100 * t["grad_p_away"]["share_away"].get<double>()) << " |\n";
  }
  md << "\nPaper (Table 1, one operating point each): No BP 88% / 55%, BP u 100% / 62%, BP p 76% / "
        "50%, "
        "BP u and p 98% / 90% (reach / avoid; reach-and-avoid >= 88% for BP u and p).\n";
  md << "\n## Every point on the validation seeds\n";
  for (const auto& mj : methods_json) {
    md << "\n### " << mj["label"].get<std::string>() << " (`" << mj["name"].get<std::string>()
       << "`, condition " << mj["condition"].get<std::string>();
    if (!mj["set"].empty()) md << ", set " << OverridesText(mj["set"]);
    md << "; " << mj["episodes_per_model"]["validation"].get<long long>() << " validation / "
       << mj["episodes_per_model"]["test"].get<long long>() << " test episodes per model";
    md << ")\n\n| # | point | reach | avoid | reach and avoid |" << spread_head
       << " steps | mean p_pred | ms / step | grad cos | grad away |\n|---|---|---|---|---|"
       << spread_rule << "---|---|---|---|---|\n";
    for (const auto& p : mj["points"]) {
      const auto& v = p["validation"];
      if (!v.is_object()) continue;
      const bool sel = mj.contains("selected") && mj["selected"]["id"] == p["id"];
      md << "| " << p["index"].get<int>() << (sel ? " *" : "") << " | "
         << OverridesText(p["overrides"]) << " | " << Pct(v, "reach_goal") << " | "
         << Pct(v, "avoid_obstacle") << " | " << Pct(v, "reach_and_avoid") << " |" << spread_cell(v)
         << " " << Steps(v) << " | " << Fmt("%.3f", v["mean_p_pred"].get<double>()) << " | "
         << Fmt("%.4f", v["control_ms_per_step"].get<double>()) << " | "
         << Fmt("%.2f", v["grad_p_away"]["mean_cosine"].get<double>()) << " | "
         << Fmt("%.0f%%", 100 * v["grad_p_away"]["share_away"].get<double>()) << " |\n";
    }
  }
  md << "\n(* = selected.) Figures (`plots/tradeoff.py` from `tradeoff.json`): `tradeoff.png` "
        "(avoid against reach on the test seeds: the Pareto front of the selected points, the "
        "other selected points, the paper's four points) and `tradeoff_grid.png` "
        "(reach-and-avoid of every grid point on validation, per method, the selected point on "
        "test). Every evaluation is one line of `records.jsonl` (config, seeds, models, metrics, "
        "git, host).\n";
  json["seconds"] = Since(t0);
  core::WriteFileAtomically(out + "/tradeoff.md", md.str());
  core::WriteFileAtomically(out + "/tradeoff.json", json.dump(2) + "\n");
  DrawPlotScript("tradeoff.py", out);
  return json;
}

}  // namespace

}  // namespace assistopt::experiments
