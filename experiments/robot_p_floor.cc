#include "experiments/robot_p_floor.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "core/atomic_file.h"
#include "core/control_objective.h"
#include "core/message.h"
#include "core/model.h"
#include "experiments/report_format.h"
#include "robot/pr2_model.h"
#include "robot/washing/wash_controller.h"
#include "solvers/registry.h"

namespace assistopt::experiments {
namespace {

constexpr int kJoints = 14, kDim = 39;

struct TraceRow {
  int attempt = 0, step = 0;
  double p_pred = 0.0;
  bool refused = false, aborted = false;
  Eigen::VectorXd u_decided, x;
};

// A trace cell as robot ablation writes it: a number, or nan / inf where the controller had
// none. Anything else names the file, the line and the column (hostile input, 2026-12-24:
// "abc" became NaN and its rows were dropped without a word, and a 1e308 attempt went
// through static_cast<int>).
double ParseCell(const std::string& cell, const std::string& where) {
  const char* begin = cell.c_str();
  char* end = nullptr;
  const double v = cell.empty() ? 0.0 : std::strtod(begin, &end);
  if (cell.empty() || end != begin + cell.size() || cell.find_first_of("xX") != std::string::npos)
    throw std::runtime_error(where + ": '" + core::ClipForMessage(cell, 40) + "' is not a number");
  return v;
}

// A count cell (attempt, step): a whole number in [0, 1e6].
int WholeCell(const std::string& cell, const std::string& where) {
  const double v = ParseCell(cell, where);
  if (!(v >= 0 && v <= 1e6 && v == std::floor(v)))
    throw std::runtime_error(where + ": " + core::NumberText(v) +
                             " is not a whole number in [0, 1e6]");
  return static_cast<int>(v);
}

// A flag cell (refused, aborted): 0 or 1.
bool FlagCell(const std::string& cell, const std::string& where) {
  const double v = ParseCell(cell, where);
  if (v != 0 && v != 1)
    throw std::runtime_error(where + ": " + core::NumberText(v) + " is not 0 or 1");
  return v == 1;
}

std::vector<TraceRow> ReadTrace(const std::string& path) {
  // ReadFile refuses FIFOs, devices and folders (a FIFO trace blocked for ever).
  std::string text = core::ReadFile(path);
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);  // a UTF-8 byte order mark
  std::istringstream in(text);
  std::string line;
  auto next_line = [&]() {
    if (!std::getline(in, line)) return false;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF line ends
    return true;
  };
  if (!next_line()) throw std::runtime_error(path + ": empty");
  std::map<std::string, int> col;
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string name;
    for (int i = 0; std::getline(ss, name, ','); ++i) {
      col[name] = i;
      names.push_back(name);
    }
  }
  auto need = [&](const std::string& name) {
    const auto it = col.find(name);
    if (it == col.end()) throw std::runtime_error(path + ": no column '" + name + "'");
    return it->second;
  };
  const int attempt = need("attempt"), step = need("step"), p = need("p_pred");
  const int refused = need("refused"), aborted = need("aborted");
  std::vector<int> u_cols, x_cols;
  for (int j = 0; j < kJoints; ++j) u_cols.push_back(need("u_decided" + std::to_string(j)));
  for (int i = 0; i < kDim; ++i) x_cols.push_back(need("x" + std::to_string(i)));
  std::vector<TraceRow> rows;
  for (int n = 2; next_line(); ++n) {
    if (line.empty()) continue;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) cells.push_back(cell);
    if (cells.size() != names.size())
      throw std::runtime_error(path + ":" + std::to_string(n) + ": " +
                               std::to_string(cells.size()) + " cells, the header has " +
                               std::to_string(names.size()));
    auto at = [&](int c) { return path + ":" + std::to_string(n) + ": " + names[c]; };
    TraceRow r;
    r.attempt = WholeCell(cells[attempt], at(attempt));
    r.step = WholeCell(cells[step], at(step));
    r.p_pred = ParseCell(cells[p], at(p));
    if (!(r.p_pred >= 0 && r.p_pred <= 1) && !std::isnan(r.p_pred))
      throw std::runtime_error(at(p) + ": " + core::NumberText(r.p_pred) +
                               " is not a prediction in [0, 1] (or nan)");
    r.refused = FlagCell(cells[refused], at(refused));
    r.aborted = FlagCell(cells[aborted], at(aborted));
    r.u_decided.resize(kJoints);
    r.x.resize(kDim);
    for (int j = 0; j < kJoints; ++j) r.u_decided[j] = ParseCell(cells[u_cols[j]], at(u_cols[j]));
    for (int i = 0; i < kDim; ++i) r.x[i] = ParseCell(cells[x_cols[i]], at(x_cols[i]));
    rows.push_back(std::move(r));
  }
  return rows;
}

// The lowest p_{t+1} the model predicts over u in `box`, searched from each start; its u in
// *argmin.
double Floor(const core::ControlObjective& objective, core::Optimizer* solver, const core::Box& box,
             const std::vector<Eigen::VectorXd>& starts, int iterations, Eigen::VectorXd* argmin) {
  double best = 2.0;
  auto keep = [&](const Eigen::VectorXd& u) {
    double cost = 0.0;
    if (!objective.Evaluate(u.data(), &cost, nullptr)) return;
    const double p = objective.LastAssistance()[0];
    if (p < best) {
      best = p;
      *argmin = u;
    }
  };
  for (Eigen::VectorXd u : starts) {
    box.Project(u);
    keep(u);
    solver->Minimize(objective, box, {.max_iterations = iterations}, &u);
    keep(u);
  }
  return best;
}

// Another training seed's model on the same trace: its own LSTM state (the same inputs).
struct Peer {
  const core::AutoregressiveModel* model;
  core::LstmState state;
  std::unique_ptr<core::ControlObjective> objective;
};

// The boxes the floor is searched in, smallest first: around the decided control (the
// start of nsgd's 5 steps of 0.01 rad: its whole path lies within 0.05 of it) and 0.2 rad,
// each inside the step's reach; the step's reach; the joint range.
const std::vector<std::string> kBoxNames = {"decided +- 0.05 rad", "decided +- 0.2 rad",
                                            "the step's reach", "the joint range"};

struct Tally {
  int traces = 0, steps = 0, alarms = 0;
  double worst_replay = 0.0, sum_p_alarm = 0.0;
  std::vector<int> avoidable = std::vector<int>(kBoxNames.size(), 0);
  std::vector<double> sum_floor = std::vector<double>(kBoxNames.size(), 0.0);
  // The other training seeds' models at each box's minimiser (where there are any).
  int peered_alarms = 0;
  double sum_peer_decided = 0.0;  // their mean p at the decided control
  std::vector<double> sum_peer = std::vector<double>(kBoxNames.size(), 0.0);
  std::vector<int> peers_agree = std::vector<int>(kBoxNames.size(), 0);
};

}  // namespace

nlohmann::json PFloor(const PFloorOptions& o, const std::string& out) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(o.traces))
    throw std::invalid_argument("p-floor: --traces " + o.traces + " is not a folder");
  // PREFIX.json in the prepared folder overwrote its data.json (hostile input, 2026-12-24).
  const fs::path out_folder = fs::weakly_canonical(fs::absolute(out)).parent_path();
  for (const std::string& input : {o.prepared, o.traces})
    if (out_folder == fs::weakly_canonical(fs::absolute(input)))
      throw std::invalid_argument("p-floor: --out " + out + " would write into the input folder " +
                                  input + ": choose a prefix elsewhere");
  const std::regex name(R"(^(rinse|scrub)_.*_t([0-9]+)_([a-z_]+)_[^_]+\.csv$)");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(o.traces)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  const robot::Pr2Model pr2({.torso_lift = o.torso_lift});
  const core::Layout layout = core::Layout::Washing();
  std::map<std::string, core::AutoregressiveModel> models;  // loaded once, by path
  auto load = [&](const std::string& path) -> const core::AutoregressiveModel& {
    if (!models.count(path)) models.emplace(path, core::LoadModel(path, layout));
    return models.at(path);
  };
  auto solver = solvers::MakeOptimizer("nlopt:lbfgs");
  core::ControlObjectiveOptions objective_options;
  objective_options.beta_s = objective_options.beta_u = 0.0;  // p alone: BCE to 0 is monotone
  objective_options.beta_p = 1.0;                             // in p_pred
  objective_options.delta_window = false;
  std::map<std::string, Tally> tally;
  nlohmann::json steps = nlohmann::json::array();
  int used = 0;
  for (const fs::path& file : files) {
    std::smatch m;
    const std::string base = file.filename().string();
    if (!std::regex_match(base, m, name)) continue;
    const std::string phase = m[1], seed = m[2], condition = m[3];
    if (!o.condition.empty() && condition != o.condition) continue;
    if (o.max_traces > 0 && used >= o.max_traces) break;
    ++used;
    const std::string model_path =
        o.prepared + "/" + phase + "/models/model_seed" + seed + ".model";
    const core::AutoregressiveModel& model = load(model_path);
    core::ControlObjective f(model, objective_options);
    std::vector<Peer> peers;
    for (const auto& e : fs::directory_iterator(o.prepared + "/" + phase + "/models")) {
      const std::string p = e.path().string();
      if (e.path().extension() != ".model" || fs::equivalent(e.path(), model_path)) continue;
      const core::AutoregressiveModel& peer = load(p);
      peers.push_back({&peer, peer.InitialState(),
                       std::make_unique<core::ControlObjective>(peer, objective_options)});
    }
    std::sort(peers.begin(), peers.end(),
              [](const Peer& a, const Peer& b) { return a.model < b.model; });
    Tally& t = tally[phase];
    ++t.traces;
    const std::vector<TraceRow> rows = ReadTrace(file.string());
    core::LstmState state = model.InitialState(), next;
    Eigen::VectorXd y, prev_sent;
    int current_attempt = -1;
    for (const TraceRow& r : rows) {
      if (r.attempt != current_attempt) {
        current_attempt = r.attempt;
        state = model.InitialState();
        for (Peer& peer : peers) peer.state = peer.model->InitialState();
        prev_sent.resize(0);
      }
      if (r.refused || !r.x.allFinite()) continue;  // nothing committed
      const Eigen::VectorXd s = r.x.head(layout.s_dim());
      const Eigen::VectorXd sent = r.x.segment(layout.u().begin, layout.u_dim());
      const double p_in = r.x[layout.p_index()];
      f.Reset(state, s, p_in, core::ControlReferences::None(layout));
      double cost = 0.0;
      double replayed = std::numeric_limits<double>::quiet_NaN();
      if (r.u_decided.allFinite() && f.Evaluate(r.u_decided.data(), &cost, nullptr))
        replayed = f.LastAssistance()[0];
      if (std::isfinite(replayed) && std::isfinite(r.p_pred))
        t.worst_replay = std::max(t.worst_replay, std::abs(replayed - r.p_pred));
      const Eigen::VectorXd centre = prev_sent.size() ? prev_sent : sent;
      const core::Box reach = robot::washing::WashController::ReachBox(pr2, centre, o.period, 1.0);
      core::Box range = reach;  // the joint limits; a continuous joint within pi of the centre
      for (robot::Arm arm : {robot::Arm::kRight, robot::Arm::kLeft}) {
        const robot::JointLimits& lim = pr2.limits(arm);
        const int off = 7 * static_cast<int>(arm);
        for (int j = 0; j < 7; ++j) {
          const double c = centre[off + j];
          range.lower[off + j] = std::isfinite(lim.lower[j]) ? lim.lower[j] : c - M_PI;
          range.upper[off + j] = std::isfinite(lim.upper[j]) ? lim.upper[j] : c + M_PI;
        }
      }
      const bool alarm = std::isfinite(r.p_pred) && r.p_pred >= o.threshold;
      const Eigen::VectorXd decided = r.u_decided.allFinite() ? r.u_decided : sent;
      std::vector<core::Box> boxes;
      for (double radius : {0.05, 0.2}) {
        core::Box b = reach;
        b.lower = b.lower.cwiseMax((decided.array() - radius).matrix());
        b.upper = b.upper.cwiseMin((decided.array() + radius).matrix());
        b.lower = b.lower.cwiseMin(b.upper);  // a decided control outside the reach: a point
        boxes.push_back(b);
      }
      boxes.push_back(reach);
      boxes.push_back(range);
      std::vector<Eigen::VectorXd> starts = {decided, sent};
      nlohmann::json floors = nlohmann::json::array();
      double previous = 1.0;
      ++t.steps;
      if (alarm) {
        ++t.alarms;
        t.sum_p_alarm += r.p_pred;
      }
      for (Peer& peer : peers)
        peer.objective->Reset(peer.state, s, p_in, core::ControlReferences::None(layout));
      auto peer_mean_at = [&](const Eigen::VectorXd& u) {
        double mean = 0.0;
        for (Peer& peer : peers) {
          double c = 0.0;
          peer.objective->Evaluate(u.data(), &c, nullptr);
          mean += peer.objective->LastAssistance()[0] / static_cast<double>(peers.size());
        }
        return mean;
      };
      if (alarm && !peers.empty()) {
        ++t.peered_alarms;
        t.sum_peer_decided += peer_mean_at(decided);
      }
      nlohmann::json peer_p = nlohmann::json::array();
      Eigen::VectorXd best_u = decided;
      for (size_t b = 0; b < boxes.size(); ++b) {
        starts.push_back(0.5 * (boxes[b].lower + boxes[b].upper));
        // Each box contains the previous one: its floor is at most the previous floor.
        Eigen::VectorXd u_b;
        const double fl_b = Floor(f, solver.get(), boxes[b], starts, o.iterations, &u_b);
        if (fl_b < previous) best_u = u_b;
        const double fl = std::min(previous, fl_b);
        previous = fl;
        floors.push_back(fl);
        // What the other seeds' models predict at that control.
        double peer_mean = std::numeric_limits<double>::quiet_NaN();
        if (!peers.empty()) {
          peer_mean = peer_mean_at(best_u);
          peer_p.push_back(peer_mean);
        }
        if (alarm) {
          t.sum_floor[b] += fl;
          if (fl < o.threshold) ++t.avoidable[b];
          if (!peers.empty()) {
            t.sum_peer[b] += peer_mean;
            if (fl < o.threshold && peer_mean < o.threshold) ++t.peers_agree[b];
          }
        }
      }
      steps.push_back({{"trace", base},
                       {"attempt", r.attempt},
                       {"step", r.step},
                       {"p_pred", r.p_pred},
                       {"p_replayed", replayed},
                       {"floors", floors},
                       {"peers_at_floor", peer_p}});
      model.Step(state, r.x, &next, &y);
      state = next;
      for (Peer& peer : peers) {
        peer.model->Step(peer.state, r.x, &next, &y);
        peer.state = next;
      }
      prev_sent = sent;
    }
  }
  if (used == 0)
    throw std::invalid_argument("p-floor: no trace of condition '" + o.condition + "' in " +
                                o.traces);
  std::ostringstream md;
  md << "# Could a control have kept p_pred under " << o.threshold << "?\n\n"
     << "`assistopt robot p-floor --prepared " << o.prepared << " --traces " << o.traces
     << " --condition " << o.condition << "`: " << used
     << " traced episodes replayed through their models; at every step the model's p_{t+1} "
        "minimised over u by L-BFGS (NLopt, "
     << o.iterations
     << " iterations per start; starts: the decided control, the sent one, each box's centre) "
        "in four nested boxes: within 0.05 rad of the decided control (nsgd's 5 steps of 0.01 "
        "rad stay inside it) and within 0.2 rad, both inside the step's reach; the step's reach "
        "(every joint of both arms within its velocity limit x "
     << o.period
     << " s of the control sent the step before, inside the joint limits: a superset of the "
        "controller's B_t); the whole joint range. Alarm: the traced p_pred >= "
     << o.threshold << " (where the paper's rule aborts).\n\n"
     << "| phase | traces | steps | replay vs traced p_pred (max abs) | alarm steps | mean p_pred "
        "there |";
  for (const std::string& b : kBoxNames) md << " alarms avoidable in " << b << " (mean floor) |";
  md << "\n|---|---|---|---|---|---|";
  for (size_t b = 0; b < kBoxNames.size(); ++b) md << "---|";
  md << "\n";
  nlohmann::json summary = nlohmann::json::object(), peers_json = nlohmann::json::object();
  for (const auto& [phase, t] : tally) {
    const double a = std::max(1, t.alarms);
    md << "| " << phase << " | " << t.traces << " | " << t.steps << " | "
       << FixedText(t.worst_replay, 6) << " | " << t.alarms << " | "
       << FixedText(t.sum_p_alarm / a, 3) << " |";
    nlohmann::json boxes = nlohmann::json::array();
    for (size_t b = 0; b < kBoxNames.size(); ++b) {
      md << " " << t.avoidable[b] << " / " << t.alarms << " (" << FixedText(t.sum_floor[b] / a, 3)
         << ") |";
      boxes.push_back({{"box", kBoxNames[b]},
                       {"alarms_avoidable", t.avoidable[b]},
                       {"mean_floor_at_alarms", t.sum_floor[b] / a}});
    }
    md << "\n";
    nlohmann::json peer_boxes = nlohmann::json::array();
    for (size_t b = 0; b < kBoxNames.size(); ++b) {
      const double pa = std::max(1, t.peered_alarms);
      peer_boxes.push_back({{"box", kBoxNames[b]},
                            {"mean_peer_p_at_minimiser", t.sum_peer[b] / pa},
                            {"alarms_avoidable_and_peers_agree", t.peers_agree[b]}});
    }
    peers_json[phase] = {
        {"alarms", t.peered_alarms},
        {"mean_peer_p_at_decided", t.sum_peer_decided / std::max(1, t.peered_alarms)},
        {"boxes", peer_boxes}};
    summary[phase] = {{"traces", t.traces}, {"steps", t.steps},
                      {"alarms", t.alarms}, {"worst_replay_error", t.worst_replay},
                      {"boxes", boxes},     {"mean_p_pred_at_alarms", t.sum_p_alarm / a}};
  }
  md << "\nThe other training seeds' models (their own replayed states) at each box's minimiser: "
        "their mean p there, and the alarms the minimiser avoids for the episode's model and for "
        "their mean alike (a control that lowers one model's p but not the others' exploits "
        "that model, not the task).\n\n| phase | alarms | peers' p at the decided control |";
  for (const std::string& b : kBoxNames) md << " " << b << ": peers' p (agree) |";
  md << "\n|---|---|---|";
  for (size_t b = 0; b < kBoxNames.size(); ++b) md << "---|";
  md << "\n";
  for (const auto& [phase, t] : tally) {
    const double pa = std::max(1, t.peered_alarms);
    md << "| " << phase << " | " << t.peered_alarms << " | "
       << FixedText(t.sum_peer_decided / pa, 3) << " |";
    for (size_t b = 0; b < kBoxNames.size(); ++b)
      md << " " << FixedText(t.sum_peer[b] / pa, 3) << " (" << t.peers_agree[b] << " / "
         << t.peered_alarms << ") |";
    md << "\n";
    summary[phase]["peers"] = peers_json[phase];
  }
  core::WriteFileAtomically(out + ".md", md.str());
  core::WriteFileAtomically(out + ".json",
                            nlohmann::json{{"summary", summary}, {"steps", steps}}.dump(1));
  std::cout << md.str();
  return summary;
}

}  // namespace assistopt::experiments
