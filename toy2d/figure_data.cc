#include "toy2d/figure_data.h"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace assistopt::toy2d {

namespace {

// The shortest text that reads back to v; empty for NaN.
void Number(std::string* out, double v) {
  if (std::isnan(v)) return;
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), v);
  out->append(buffer, result.ptr);
}

void Field(std::string* out, double v) {
  out->push_back(',');
  Number(out, v);
}

const std::string& CheckedText(const std::string& text, const char* what) {
  if (text.find_first_of(",\"\r\n") != std::string::npos) {
    throw std::invalid_argument(std::string("FigureEpisodesCsv: ") + what + " '" + text +
                                "' holds a comma, a quote or a line break");
  }
  return text;
}

}  // namespace

std::string FigureEpisodesCsv(const std::vector<FigureEpisode>& episodes) {
  std::string csv =
      "condition,label,seed,outcome,t,agent_x,agent_y,obstacle_x,obstacle_y,touching,u_x,u_y,p,"
      "p_pred\n";
  for (const FigureEpisode& f : episodes) {
    const EpisodeResult& e = f.episode;
    const auto p_pred = e.extras.find("p_pred");
    const std::string prefix = CheckedText(f.condition, "condition") + "," +
                               CheckedText(f.label, "label") + "," + std::to_string(e.seed) + "," +
                               e.outcome() + ",";
    for (size_t t = 0; t < e.agent.size(); ++t) {
      csv += prefix + std::to_string(t);
      Field(&csv, e.agent[t].x());
      Field(&csv, e.agent[t].y());
      const bool has_obstacle = t < e.obstacle.size();
      Field(&csv, has_obstacle ? e.obstacle[t].x() : NAN);
      Field(&csv, has_obstacle ? e.obstacle[t].y() : NAN);
      Field(&csv, t >= 1 && t - 1 < e.touching.size() && e.touching[t - 1] ? 1.0 : 0.0);
      const bool step = t < e.u.size();
      Field(&csv, step ? e.u[t].x() : NAN);
      Field(&csv, step ? e.u[t].y() : NAN);
      Field(&csv, t < e.p.size() ? e.p[t] : NAN);
      Field(&csv, p_pred != e.extras.end() && t < p_pred->second.size() ? p_pred->second[t] : NAN);
      csv += '\n';
    }
  }
  return csv;
}

std::string LearningCurvesCsv(const std::vector<LearningCurve>& curves) {
  std::string csv = "collection_first_seed,training_seed,epoch,train_loss,validation_loss\n";
  for (const LearningCurve& c : curves) {
    for (const core::EpochRecord& h : c.history) {
      csv += std::to_string(c.collection_first_seed) + "," + std::to_string(c.training_seed) + "," +
             std::to_string(h.epoch);
      Field(&csv, h.train.total);
      Field(&csv, c.has_validation ? h.validation.total : NAN);
      csv += '\n';
    }
  }
  return csv;
}

}  // namespace assistopt::toy2d
