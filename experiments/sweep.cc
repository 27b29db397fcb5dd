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
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/atomic_file.h"
#include "core/elapsed.h"
#include "core/intervals.h"
#include "core/message.h"
#include "core/model.h"
#include "core/parallel_for.h"
#include "core/trainer.h"
#include "experiments/config_section.h"
#include "experiments/run_record.h"
#include "experiments/sweep_report.h"
#include "experiments/train_model.h"
#include "toy2d/collect.h"

namespace assistopt::experiments {

namespace {

using Clock = std::chrono::steady_clock;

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

// Every worker takes the next point (core::ParallelFor); solvers that are not re-entrant
// (Ipopt) serialise themselves inside their adapter.
void RunScheduled(const std::vector<const SweepPoint*>& todo, int jobs,
                  const std::function<void(const SweepPoint&)>& fn) {
  core::ParallelFor(static_cast<int>(todo.size()), jobs, [&](int i, int) { fn(*todo[i]); });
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
                    SeedRangeText(*ranges[i].second) + " overlap the " + ranges[j].first +
                    " seeds " + SeedRangeText(*ranges[j].second));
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
  const YAML::Node root = LoadYamlFile(path, "sweep");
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
                                   SeedRangeText(games) +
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

namespace {

// "metrics.reach_goal = 1e+308" for messages (the JSON as written, clipped).
std::string FieldText(const std::string& name, const nlohmann::json& value) {
  return name + " = " + core::ClipForMessage(value.dump(), 40);
}

std::string RangeText(double lo, double hi) {
  char b[64];
  std::snprintf(b, sizeof(b), "[%g, %g]", lo, hi);
  return b;
}

bool InRange(const nlohmann::json& v, double lo, double hi) {
  return v.is_number() && v.get<double>() >= lo && v.get<double>() <= hi;
}

// Empty when j[key] is a number in [lo, hi]; else why not, naming `path`.key.
std::string NumberProblem(const nlohmann::json& j, const std::string& path, const char* key,
                          double lo, double hi) {
  const std::string name = path + "." + key;
  if (!j.contains(key)) return name + " is missing";
  if (!InRange(j[key], lo, hi))
    return FieldText(name, j[key]) + " is not a number in " + RangeText(lo, hi);
  return "";
}

// Empty when j[key] is a [lower, upper] pair of numbers in [lo, hi] with lower <= upper.
std::string PairProblem(const nlohmann::json& j, const std::string& path, const char* key,
                        double lo, double hi) {
  const std::string name = path + "." + key;
  if (!j.contains(key)) return name + " is missing";
  const nlohmann::json& v = j[key];
  if (!v.is_array() || v.size() != 2 || !InRange(v[0], lo, hi) || !InRange(v[1], lo, hi) ||
      v[0].get<double>() > v[1].get<double>())
    return FieldText(name, v) + " is not a [lower, upper] pair in " + RangeText(lo, hi);
  return "";
}

}  // namespace

std::string SweepRecordProblem(const nlohmann::json& r) {
  if (!r.is_object()) return "not a JSON object";
  if (!r.contains("split") || (r["split"] != "validation" && r["split"] != "test"))
    return "split is not \"validation\" or \"test\"";
  if (!r.contains("method") || !r["method"].is_string()) return "method is not a string";
  if (!r.contains("point_index") || !r["point_index"].is_number_integer() ||
      r["point_index"].get<long long>() < 0 || r["point_index"].get<long long>() > 1000000000)
    return "point_index is not a whole number in [0, 1e9]";
  if (!r.contains("metrics") || !r["metrics"].is_object()) return "metrics is not an object";
  const nlohmann::json& m = r["metrics"];
  const double inf = std::numeric_limits<double>::infinity();
  for (const char* rate : {"reach_goal", "avoid_obstacle", "reach_and_avoid"}) {
    if (std::string why = NumberProblem(m, "metrics", rate, 0, 1); !why.empty()) return why;
    const std::string ci = std::string(rate) + "_ci95";
    if (std::string why = PairProblem(m, "metrics", ci.c_str(), 0, 1); !why.empty()) return why;
  }
  if (std::string why = NumberProblem(m, "metrics", "mean_p_pred", 0, 1); !why.empty()) return why;
  if (std::string why = NumberProblem(m, "metrics", "control_ms_per_step", 0, 1e300); !why.empty())
    return why;
  if (!m.contains("avg_steps")) return "metrics.avg_steps is missing";
  if (!m["avg_steps"].is_null()) {
    if (std::string why = NumberProblem(m, "metrics", "avg_steps", 0, 1e300); !why.empty())
      return why;
    if (std::string why = PairProblem(m, "metrics", "avg_steps_ci95", -inf, inf); !why.empty())
      return why;
  }
  if (!m.contains("grad_p_away") || !m["grad_p_away"].is_object())
    return "metrics.grad_p_away is not an object";
  const nlohmann::json& g = m["grad_p_away"];
  if (std::string why = NumberProblem(g, "metrics.grad_p_away", "share_away", 0, 1); !why.empty())
    return why;
  if (std::string why = NumberProblem(g, "metrics.grad_p_away", "mean_cosine", -1, 1); !why.empty())
    return why;
  if (m.contains("between_datasets")) {
    const nlohmann::json& b = m["between_datasets"];
    if (!b.is_object()) return "metrics.between_datasets is not an object";
    for (const char* k : {"reach_and_avoid_min", "reach_and_avoid_max"})
      if (std::string why = NumberProblem(b, "metrics.between_datasets", k, 0, 1); !why.empty())
        return why;
  }
  return "";
}

RecordCheck PlanRecordCheck(const std::vector<SweepPoint>& points, const std::string& plan) {
  auto index = std::make_shared<std::map<std::string, const SweepPoint*>>();
  for (const SweepPoint& p : points) (*index)[p.id] = &p;
  return [index, plan](const nlohmann::json& r) -> std::string {
    if (std::string why = SweepRecordProblem(r); !why.empty()) return why;
    const auto it = index->find(r["id"].get<std::string>());
    if (it == index->end()) {
      // A record of an earlier grid is history (kept, and ignored by the selection); one
      // that claims this plan cannot name a point the plan does not have.
      if (r.value("plan", "") == plan) return "names no point of this sweep's plan";
      return "";
    }
    const SweepPoint& p = *it->second;
    if (r["method"] != p.method)
      return "method '" + core::ClipForMessage(r["method"].get<std::string>(), 40) +
             "', the plan's point with this id is method '" + p.method + "'";
    if (r["point_index"].get<long long>() != p.index)
      return "point_index " + std::to_string(r["point_index"].get<long long>()) +
             ", the plan's point with this id is #" + std::to_string(p.index);
    return "";
  };
}

std::vector<nlohmann::json> ReadRecords(const std::string& path, const RecordCheck& check) {
  std::vector<nlohmann::json> records;
  for (auto& [number, r] : ReadRecordLines(path, "sweep", check)) records.push_back(std::move(r));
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
  if (c.checkpoints) options.checkpoint_path = out + "/" + job.path() + ".checkpoint";
  const core::TrainingResult r = TrainAndSaveModel(
      data, options,
      {{"model_key", job.key}, {"collection_first_seed", std::to_string(collection.first_seed)}},
      out + "/" + job.path());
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
                         {"seconds", core::SecondsSince(t0)}};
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
        try {
          info = nlohmann::json::parse(core::ReadFile(file + ".json"));
        } catch (const nlohmann::json::exception& e) {  // a bare JSON message named no file
          throw std::runtime_error(file +
                                   ".json: not valid JSON: " + core::ClipForMessage(e.what(), 200));
        }
      } else {
        std::fprintf(stderr, "sweep: training model %s seed %lld ...\n", job.key.c_str(), job.seed);
        info = TrainModel(job, out_);
        trained_now = true;
      }
    }
    core::AutoregressiveModel m = core::LoadModel(file, core::Layout::Toy2d());
    // A cached file is the model of its name: another valid model put in its place was used
    // without a word (hostile input), also one from another command, without a key. Every model
    // a sweep trains carries its key and seed.
    const auto& meta = m.metadata();
    const auto key_it = meta.find("model_key"), seed_it = meta.find("training_seed");
    if (key_it == meta.end() || key_it->second != job.key || seed_it == meta.end() ||
        seed_it->second != std::to_string(job.seed))
      throw std::runtime_error(file + ": the cached model was trained for key '" +
                               (key_it != meta.end() ? key_it->second : std::string("?")) +
                               "' seed " +
                               (seed_it != meta.end() ? seed_it->second : std::string("?")) +
                               ", not for '" + job.key + "' seed " + std::to_string(job.seed));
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
  const std::vector<nlohmann::json> merged =
      MergeShardRecords(out, shard_dirs, plan, &duplicates, PlanRecordCheck(points, plan));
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

// --- 1. Set-up and resume: the records file and what is recorded already.
struct RecordsFile {
  std::string path;  // a shard appends to its own file; the plan to records.jsonl
  std::vector<nlohmann::json> records;  // this file's, then each record appended
  std::set<std::string> done;           // "id/split" recorded by any process in the folder
};

RecordsFile OpenRecords(const std::string& out, const ShardSpec& shard, const RecordCheck& check) {
  RecordsFile file;
  file.path = shard.whole() ? out + "/records.jsonl" : ShardRecordsPath(out, shard);
  file.records = ReadRecords(file.path, check);
  if (std::filesystem::exists(file.path) && std::filesystem::file_size(file.path) > 0) {
    const std::string text = core::ReadFile(file.path);
    if (text.back() != '\n') std::ofstream(file.path, std::ios::app) << "\n";  // after a torn line
  }
  for (const auto& r : file.records)
    file.done.insert(r.value("id", "") + "/" + r.value("split", ""));
  if (!shard.whole()) {
    // What any process recorded in this folder is done (a resubmitted shard, a shard of
    // another N, a finished single-process run).
    std::vector<std::string> files = ShardRecordFiles(out);
    files.push_back(out + "/records.jsonl");
    for (const std::string& f : files) {
      if (f == file.path) continue;
      for (const auto& r : ReadRecords(f, check))
        file.done.insert(r.value("id", "") + "/" + r.value("split", ""));
    }
  }
  return file;
}

// --- 2. Models: one per distinct data/training setting and training seed, in plan order.
std::vector<ModelJob> PlanModelJobs(const SweepConfig& config,
                                    const std::vector<SweepPoint>& points) {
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
  return jobs;
}

struct ModelStage {
  size_t own_jobs = 0;  // the jobs this process trained or loaded up front
  double seconds = 0;
};

// A shard trains its share of the models first (model job i for i % N == K); the models
// of other shards' shares are trained or waited for when a point needs them.
ModelStage PrepareModels(const SweepConfig& config, const std::vector<ModelJob>& jobs,
                         const ShardSpec& shard, ModelStore* store) {
  std::vector<ModelJob> own_jobs;
  for (size_t i = 0; i < jobs.size(); ++i)
    if (shard.Owns(i)) own_jobs.push_back(jobs[i]);
  const auto t_models = Clock::now();
  core::ParallelFor(static_cast<int>(own_jobs.size()), config.jobs,
                    [&](int i, int) { store->Get(own_jobs[i]); });
  ModelStage stage{own_jobs.size(), core::SecondsSince(t_models)};
  std::fprintf(stderr, "sweep: %zu models (%d trained) in %.0f s\n", stage.own_jobs,
               store->trained(), stage.seconds);
  return stage;
}

// --- 3. One evaluation: a point on a split's seeds, pooled over datasets x training seeds.
struct PointEvaluation {
  nlohmann::json metrics;                             // pooled, with the between-dataset spread
  nlohmann::json per_seed = nlohmann::json::array();  // one row per model (not for ensembles)
  nlohmann::json per_dataset = nlohmann::json::array();
  nlohmann::json models = nlohmann::json::array();  // the training records of the models used
};

PointEvaluation EvaluateOnSeeds(const SweepConfig& config, const SweepPoint& p,
                                const SeedRange& range, ModelStore* store) {
  PointEvaluation e;
  std::vector<ConditionResult> parts;
  std::vector<double> dataset_rates;
  for (int k = 0; k < p.config.datasets; ++k) {
    std::vector<const core::AutoregressiveModel*> dataset_models;
    for (long long s : config.training_seeds) {
      const auto [model, info] = store->Get(ModelJob{p.dataset_model_keys[k], s, &p, k});
      e.models.push_back(*info);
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
      e.per_seed.push_back(m);
    }
    const ConditionResult in_dataset = Pool(dataset_parts);
    nlohmann::json m = MetricsJson(in_dataset);
    m["dataset"] = k;
    m["collection_first_seed"] = p.config.CollectionFor(k).first_seed;
    e.per_dataset.push_back(m);
    dataset_rates.push_back(in_dataset.metrics.reach_and_avoid_rate);
    parts.insert(parts.end(), dataset_parts.begin(), dataset_parts.end());
  }
  const core::Spread spread = core::SpreadOf(dataset_rates);
  e.metrics = MetricsJson(Pool(parts));
  e.metrics["between_datasets"] = {
      {"datasets", spread.groups},
      {"reach_and_avoid_mean", spread.mean},
      {"reach_and_avoid_mean_ci95", {spread.mean_ci.lower, spread.mean_ci.upper}},
      {"reach_and_avoid_min", spread.min},
      {"reach_and_avoid_max", spread.max}};
  return e;
}

// Evaluates points on a split and appends one self-describing record each. Called from
// RunScheduled's workers: the records file is appended to under a lock.
class PointEvaluator {
 public:
  PointEvaluator(const SweepConfig& config, std::string plan, const nlohmann::json& run,
                 ModelStore* store, RecordsFile* records)
      : config_(config), plan_(std::move(plan)), run_(run), store_(store), records_(records) {}

  void operator()(const SweepPoint& p, const std::string& split) {
    const SweepMethod& method =
        *std::find_if(config_.methods.begin(), config_.methods.end(),
                      [&](const SweepMethod& m) { return m.name == p.method; });
    SeedRange range = split == "test" ? config_.test : config_.validation;
    const long long cap = split == "test" ? method.test_episodes : method.validation_episodes;
    if (cap > 0) range.count = std::min(range.count, cap);
    const auto t_point = Clock::now();
    PointEvaluation e = EvaluateOnSeeds(config_, p, range, store_);
    Append(Record(p, method, split, range, std::move(e), t_point));
  }

 private:
  nlohmann::json Record(const SweepPoint& p, const SweepMethod& method, const std::string& split,
                        const SeedRange& range, PointEvaluation e,
                        Clock::time_point t_point) const {
    nlohmann::json overrides = nlohmann::json::object();
    for (const auto& [k, v] : p.overrides) overrides[k] = v;
    nlohmann::json set = nlohmann::json::object();
    for (const auto& [k, v] : method.set) set[k] = v;
    for (const auto& [k, v] : config_.global_set) set[k] = v;
    return {{"id", p.id},
            {"split", split},
            {"plan", plan_},
            {"method", p.method},
            {"label", method.label},
            {"condition", method.condition},
            {"point_index", p.index},
            {"overrides", overrides},
            {"set", set},
            {"seeds", {{"first", range.first}, {"episodes", range.count}}},
            {"training_seeds", config_.training_seeds},
            {"model_key", p.model_key},
            {"models", std::move(e.models)},
            {"metrics", std::move(e.metrics)},
            {"per_training_seed", std::move(e.per_seed)},
            {"per_dataset", std::move(e.per_dataset)},
            {"seconds", core::SecondsSince(t_point)},
            {"sweep_file", config_.file},
            {"base_file", config_.base_file},
            {"git", run_["git"]},
            {"host", run_["host"]},
            {"cpu", run_["cpu"]},
            {"compiler", run_["compiler"]},
            {"finished_utc", RunRecord(0, nullptr)["started_utc"]},
            {"resolved_config", p.resolved}};
  }

  // Appends `record` to the records file and prints its progress line.
  void Append(const nlohmann::json& record) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::ofstream f(records_->path, std::ios::app);
    f << record.dump() << "\n";
    f.flush();
    if (!f) throw std::runtime_error(records_->path + ": cannot append a record");
    records_->records.push_back(record);
    const std::string split = record["split"].get<std::string>();
    records_->done.insert(record["id"].get<std::string>() + "/" + split);
    const auto& m = record["metrics"];
    std::fprintf(stderr, "sweep: %-7s %s #%d %s: reach %.2f avoid %.2f r&a %.2f (%.1f s)\n",
                 split.c_str(), record["method"].get<std::string>().c_str(),
                 record["point_index"].get<int>(), SweepOverridesText(record["overrides"]).c_str(),
                 m["reach_goal"].get<double>(), m["avoid_obstacle"].get<double>(),
                 m["reach_and_avoid"].get<double>(), record["seconds"].get<double>());
  }

  const SweepConfig& config_;
  const std::string plan_;
  const nlohmann::json& run_;
  ModelStore* store_;
  RecordsFile* records_;
  std::mutex mutex_;
};

// --- 4. Every point of this process on the validation seeds (those not recorded yet).
struct ValidationStage {
  size_t owned = 0;      // points of this shard (all points for the whole plan)
  size_t evaluated = 0;  // by this invocation
  size_t skipped = 0;    // already recorded
  double seconds = 0;
};

ValidationStage EvaluateValidation(const SweepConfig& config, const std::vector<SweepPoint>& points,
                                   const ShardSpec& shard, const RecordsFile& records,
                                   PointEvaluator* evaluate) {
  ValidationStage stage;
  std::vector<const SweepPoint*> todo;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!shard.Owns(i)) continue;
    ++stage.owned;
    if (!records.done.count(points[i].id + "/validation")) todo.push_back(&points[i]);
  }
  const auto t_validation = Clock::now();
  stage.evaluated = todo.size();
  stage.skipped = stage.owned - todo.size();
  RunScheduled(todo, config.jobs, [&](const SweepPoint& p) { (*evaluate)(p, "validation"); });
  stage.seconds = core::SecondsSince(t_validation);
  return stage;
}

// A shard stops after its validation points: the test evaluations need every shard's
// validation records (`sweep merge` runs them). Its summary, printed and returned.
nlohmann::json ShardSummary(const ShardSpec& shard, const std::string& plan,
                            const ValidationStage& validation, const ModelStage& models,
                            int trained, const std::string& records_path, Clock::time_point t0) {
  std::fprintf(
      stderr,
      "sweep: shard %s: %zu of %zu points evaluated (%zu already recorded), %d models trained, "
      "%.0f s\n",
      shard.Name().c_str(), validation.evaluated, validation.owned, validation.skipped, trained,
      core::SecondsSince(t0));
  return {{"shard", shard.Name()},
          {"plan", plan},
          {"points", validation.owned},
          {"validation_evaluated", validation.evaluated},
          {"validation_skipped", validation.skipped},
          {"models", models.own_jobs},
          {"models_trained", trained},
          {"records", records_path},
          {"seconds", core::SecondsSince(t0)}};
}

// --- 5. Selection on validation only, then the selected points on the test seeds.
struct TestStage {
  std::vector<std::pair<std::string, std::string>> selected;  // (method, point id)
  size_t evaluated = 0;
  double seconds = 0;
};

TestStage EvaluateSelected(const SweepConfig& config, const std::vector<SweepPoint>& points,
                           const RecordsFile& records, PointEvaluator* evaluate) {
  TestStage stage;
  std::map<std::string, const SweepPoint*> by_id;
  for (const SweepPoint& p : points) by_id[p.id] = &p;
  stage.selected = SelectOnValidation(points, records.records);
  std::vector<const SweepPoint*> test_todo;
  for (const auto& [method, id] : stage.selected) {
    if (!records.done.count(id + "/test")) test_todo.push_back(by_id.at(id));
  }
  const auto t_test = Clock::now();
  RunScheduled(test_todo, config.jobs, [&](const SweepPoint& p) { (*evaluate)(p, "test"); });
  stage.evaluated = test_todo.size();
  stage.seconds = core::SecondsSince(t_test);
  return stage;
}

// RunSweep on an expanded plan (a merge has expanded it already): the stages above, then
// (6) the result and (7) its reporters (sweep_report.h).
nlohmann::json RunPlan(const SweepConfig& config, const std::vector<SweepPoint>& points,
                       const SweepOptions& options) {
  const auto t0 = Clock::now();
  const std::string& out = options.out;
  std::filesystem::create_directories(out + "/models");
  const ShardSpec& shard = options.shard;
  const std::string plan = SweepPlanHash(config, points);
  RecordsFile records = OpenRecords(out, shard, PlanRecordCheck(points, plan));
  std::fprintf(stderr, "sweep: %zu points in %zu methods, %zu records already in %s\n",
               points.size(), config.methods.size(), records.records.size(), records.path.c_str());

  const std::vector<ModelJob> jobs = PlanModelJobs(config, points);
  ModelStore store(out);
  const ModelStage models = PrepareModels(config, jobs, shard, &store);

  const nlohmann::json run = RunRecord(options.seed, nlohmann::json::object());
  PointEvaluator evaluate(config, plan, run, &store, &records);
  const ValidationStage validation = EvaluateValidation(config, points, shard, records, &evaluate);
  if (!shard.whole())
    return ShardSummary(shard, plan, validation, models, store.trained(), records.path, t0);
  TestStage test = EvaluateSelected(config, points, records, &evaluate);

  SweepResult result;
  result.config = &config;
  result.points = &points;
  result.run = run;
  result.records = std::move(records.records);
  result.selected = std::move(test.selected);
  result.validation_evaluated = validation.evaluated;
  result.validation_skipped = validation.skipped;
  result.test_evaluated = test.evaluated;
  result.models = jobs.size();
  result.models_trained = store.trained();
  result.model_seconds = models.seconds;
  result.validation_seconds = validation.seconds;
  result.test_seconds = test.seconds;
  result.started = t0;
  nlohmann::json json = SweepJson(result);
  if (options.write_report) WriteSweepReport(result, out, &json);
  return json;
}

}  // namespace

}  // namespace assistopt::experiments
