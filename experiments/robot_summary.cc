#include "experiments/robot_summary.h"

#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "core/message.h"
#include "experiments/report_format.h"

namespace assistopt::experiments {
namespace {

// One pooled row of a washing.json, as the table reads it.
struct Row {
  std::string phase, condition, solver;
  int episodes = 0, successes = 0;
  double share = 0, share_lo = 0, share_hi = 0;
  double dropped = 0, aborts = 0;
};

const nlohmann::json& Field(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key))
    throw std::runtime_error(where + ": no field '" + key + "'");
  return j.at(key);
}

double Number(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = Field(j, key, where);
  if (!v.is_number()) throw std::runtime_error(where + ": field '" + key + "' is not a number");
  return v.get<double>();
}

std::string Text(const nlohmann::json& j, const char* key, const std::string& where) {
  const nlohmann::json& v = Field(j, key, where);
  if (!v.is_string()) throw std::runtime_error(where + ": field '" + key + "' is not a string");
  return v.get<std::string>();
}

// A string as a table cell: '|' and line breaks would split the row.
std::string Cell(std::string text) {
  for (char& c : text)
    if (c == '|' || c == '\n' || c == '\r') c = ' ';
  return text;
}

std::vector<Row> ReadRows(const std::string& label, const nlohmann::json& run) {
  const nlohmann::json& pooled = Field(run, "pooled", label);
  if (!pooled.is_array()) throw std::runtime_error(label + ": field 'pooled' is not a list");
  std::vector<Row> rows;
  for (size_t i = 0; i < pooled.size(); ++i) {
    const nlohmann::json& p = pooled[i];
    const std::string where = label + ": pooled[" + std::to_string(i) + "]";
    // A damaged washing.json showed as "-7%" success or an overflowed count (hostile input):
    // every figure the table prints must be one an ablation can write. The counts are checked
    // as read, before they become ints (casting 1e308 to int is undefined).
    auto fail = [&](const std::string& why) { throw std::runtime_error(where + ": " + why); };
    Row r;
    r.phase = Text(p, "phase", where);
    r.condition = Text(p, "condition", where);
    r.solver = Text(p, "solver", where);
    if (r.phase != "rinse" && r.phase != "scrub")
      fail("phase '" + r.phase + "' is not rinse or scrub");
    const double episodes = Number(p, "episodes", where), successes = Number(p, "successes", where);
    if (!(episodes >= 1 && episodes <= 1e9 && episodes == std::floor(episodes)))
      fail("episodes is not a whole number in [1, 1e9]");
    if (!(successes >= 0 && successes <= episodes && successes == std::floor(successes)))
      fail("successes is not a whole number in [0, episodes]");
    r.episodes = static_cast<int>(episodes);
    r.successes = static_cast<int>(successes);
    const nlohmann::json& mean = Field(p, "mean", where);
    r.share = Number(mean, "assistance_share", where + ".mean");
    r.dropped = Number(mean, "dropped", where + ".mean");
    r.aborts = Number(mean, "aborts", where + ".mean");
    const nlohmann::json& ci = Field(Field(p, "ci", where), "assistance_share", where + ".ci");
    if (!ci.is_array() || ci.size() != 2 || !ci[0].is_number() || !ci[1].is_number())
      throw std::runtime_error(where + ".ci: field 'assistance_share' is not [low, high]");
    r.share_lo = ci[0].get<double>();
    r.share_hi = ci[1].get<double>();
    if (!(std::isfinite(r.share_lo) && std::isfinite(r.share_hi) && r.share >= 0 && r.share <= 1 &&
          r.share_lo <= r.share && r.share <= r.share_hi))
      fail("the person's share is not in [0, 1] inside its interval");
    if (!(r.dropped >= 0 && r.dropped <= 1 && r.aborts >= 0 && std::isfinite(r.aborts)))
      fail("mean.dropped must lie in [0, 1] and mean.aborts be finite and >= 0");
    for (const Row& other : rows)
      if (other.phase == r.phase && other.condition == r.condition && other.solver == r.solver)
        fail("a second row for " + r.phase + " " + r.condition + " / " + r.solver);
    rows.push_back(r);
  }
  if (rows.empty()) throw std::runtime_error(label + ": field 'pooled' has no rows");
  return rows;
}

std::string Share(const Row& r) {
  return FixedText(r.share, 3) + " [" + FixedText(r.share_lo, 3) + ", " + FixedText(r.share_hi, 3) +
         "]";
}

}  // namespace

std::string AblationSummaryTable(const std::vector<std::pair<std::string, nlohmann::json>>& runs) {
  std::vector<std::pair<std::string, std::vector<Row>>> all;
  for (const auto& [label, run] : runs) all.emplace_back(label, ReadRows(label, run));
  std::ostringstream o;
  o << "# Washing ablations side by side\n\n"
    << "Each row against its own run's No BP row (the same episodes' scenes, models and person). "
       "Goal (issue 11): the person needed at least 50% less often than No BP with disjoint 95% "
       "intervals. Success, drops (share of episodes) and aborts (per episode) say what a lower "
       "share cost: a dropped dish ends its episode, so the person has less to correct.\n\n"
    << "| run | git | started (UTC) | episodes |\n|---|---|---|---|\n";
  for (const auto& [label, run] : runs) {
    // Each read checked: a number for git, a string for run, 1e308 episodes failed as bare
    // JSON type errors or printed -2147483648 (hostile input, 2026-12-24).
    const nlohmann::json record = run.contains("run") ? run["run"] : nlohmann::json::object();
    if (!record.is_object()) throw std::runtime_error(label + ": field 'run' is not an object");
    auto text = [&](const char* key) {
      return record.contains(key) ? Cell(Text(record, key, label + ".run")) : std::string("?");
    };
    const double episodes = Number(run, "episodes", label);
    if (!(episodes >= 0 && episodes <= 1e9 && episodes == std::floor(episodes)))
      throw std::runtime_error(label + ": field 'episodes' = " + core::NumberText(episodes) +
                               " is not a count");
    o << "| " << Cell(label) << " | " << text("git").substr(0, 7) << " | " << text("started_utc")
      << " | " << static_cast<long long>(episodes) << " |\n";
  }
  for (const char* phase : {"rinse", "scrub"}) {
    std::ostringstream t;
    int compared = 0, met = 0, met_without_drops = 0, disjoint_less = 0;
    double best = -1e300;  // the largest reduction among rows dropping under 5% of the dishes
    std::string best_row;
    for (const auto& [label, rows] : all) {
      const Row* base = nullptr;
      for (const Row& r : rows)
        if (r.phase == phase && r.condition == "no_bp") base = &r;
      for (const Row& r : rows) {
        if (r.phase != phase) continue;
        std::string change = "-", verdict = "-";
        if (base && &r != base) {
          ++compared;
          const bool disjoint = r.share_hi < base->share_lo || base->share_hi < r.share_lo;
          const double reduction = base->share > 0 ? 1.0 - r.share / base->share : 0.0;
          change = (reduction >= 0 ? "-" : "+") + PercentText(std::abs(reduction));
          const bool goal = disjoint && reduction >= 0.5;
          met += goal;
          met_without_drops += goal && r.dropped < 0.05;
          disjoint_less += disjoint && reduction > 0;
          if (r.dropped < 0.05 && reduction > best) {
            best = reduction;
            best_row = label + " " + r.condition + " / " + r.solver + " (" + change + ", " +
                       (disjoint ? "disjoint" : "overlapping") + ")";
          }
          verdict = goal       ? "**met**"
                    : disjoint ? (reduction > 0 ? "less, < 50%" : "more")
                               : "overlap";
        } else if (!base) {
          verdict = "no No BP row";
        }
        t << "| " << label << " | " << r.condition << " | " << r.solver << " | " << r.episodes
          << " | " << PercentText(static_cast<double>(r.successes) / r.episodes) << " | "
          << Share(r) << " | " << change << " | " << verdict << " | " << PercentText(r.dropped)
          << " | " << FixedText(r.aborts, 2) << " |\n";
      }
    }
    if (t.str().empty()) continue;
    o << "\n## " << phase << "\n\n"
      << "| run | condition | solver | episodes | success | person's share [95%] | vs No BP | goal "
         "| drops | aborts |\n"
      << "|---|---|---|---|---|---|---|---|---|---|\n"
      << t.str() << "\nRows against a No BP row: " << compared << "; meeting the goal: " << met
      << " (" << met_without_drops << " of them dropping under 5% of the dishes); less often "
      << "with disjoint intervals: " << disjoint_less << ".";
    if (!best_row.empty())
      o << " The largest reduction among rows dropping under 5% of the dishes: " << best_row << ".";
    o << "\n";
  }
  return o.str();
}

}  // namespace assistopt::experiments
