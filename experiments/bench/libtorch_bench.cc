// The LibTorch peer of core_bench.cc (issue 13, "a fair peer in the same run"): the same
// model and the same work in LibTorch, one thread, under the same benchmark names, so that
// scripts/bench_peer.sh can run both binaries back to back and put them side by side.
//   assistopt_bench_libtorch --benchmark_filter='Model|Training|Control'
//
// The torch model is a copy of an assistopt model (torch::nn::LSTM 39 -> 39 and a
// torch::nn::Linear head; PyTorch's gate order i, f, g, o is assistopt's, b_hh = 0), and
// before any benchmark runs a self-check compares the two: the model step, the training
// loss and the control objective's cost and gradient agree, and a few Adam steps lower
// the loss in both. A failed check exits with status 1 and no timings.
//
// What each benchmark does, mirroring core_bench.cc:
//   BM_ModelStep/dim          one lstm_cell + head from a stored state, double, InferenceMode
//   BM_ModelStepFloat/dim:d/kernel:0   the same in float (LibTorch's own kernels)
//   BM_TrainingStep           batch 4, T = 150, 39 dims: nn::LSTM forward, head, loss
//                             (MSE(s) + MSE(u) + BCE-with-logits(p)), backward, Adam, float
//   BM_ControlStep/history:n/H:1   5 normalised-gradient steps on u from the cached LSTM
//                             state (forward through cell and head, the eq. 12 loss with
//                             its delta window, autograd to u, u -= eps g/|g|, clamp to
//                             the box) and the prediction at the chosen u, double
#include <benchmark/benchmark.h>
#include <torch/torch.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/control_objective.h"
#include "core/lstm.h"
#include "core/model.h"
#include "core/random.h"
#include "core/trainer.h"

namespace assistopt {
namespace {

using torch::indexing::Slice;

core::Layout LayoutForDim(int dim) {
  return dim == 39 ? core::Layout::Washing() : core::Layout::Toy2d();
}

core::AutoregressiveModel MakeModel(int dim, int hidden = 39) {
  const core::Layout layout = LayoutForDim(dim);
  return core::AutoregressiveModel(layout, core::Normalizer(layout.dim()), hidden, 1);
}

// Eigen (column-major) -> a tensor of the given type, owning its data.
torch::Tensor MatrixToTensor(const Eigen::MatrixXd& m, torch::Dtype dtype) {
  Eigen::MatrixXd copy = m;
  return torch::from_blob(copy.data(), {copy.cols(), copy.rows()}, torch::kDouble)
      .t()
      .to(dtype)
      .contiguous();
}

torch::Tensor ToTensor(const Eigen::VectorXd& v, torch::Dtype dtype) {
  Eigen::VectorXd copy = v;
  return torch::from_blob(copy.data(), {copy.size()}, torch::kDouble).to(dtype).clone();
}

Eigen::VectorXd ToEigen(const torch::Tensor& t) {
  const torch::Tensor d = t.detach().to(torch::kDouble).contiguous().view({-1});
  return Eigen::Map<const Eigen::VectorXd>(d.data_ptr<double>(), d.numel());
}

// The assistopt model in LibTorch: the modules train, the step paths call lstm_cell on
// the same parameters (LibTorch's cheapest one-step path).
struct TorchModel {
  torch::nn::LSTM lstm{nullptr};
  torch::nn::Linear head{nullptr};
  torch::Tensor w_ih, w_hh, b_ih, b_hh;
  int dim = 0, hidden = 0;

  TorchModel(const core::AutoregressiveModel& model, torch::Dtype dtype)
      : dim(model.dim()), hidden(model.hidden()) {
    lstm = torch::nn::LSTM(torch::nn::LSTMOptions(dim, hidden));
    head = torch::nn::Linear(hidden, dim);
    lstm->to(dtype);
    head->to(dtype);
    const core::LstmWeights& w = model.weights();
    auto params = lstm->named_parameters();
    w_ih = params["weight_ih_l0"];
    w_hh = params["weight_hh_l0"];
    b_ih = params["bias_ih_l0"];
    b_hh = params["bias_hh_l0"];
    torch::NoGradGuard no_grad;
    w_ih.copy_(MatrixToTensor(w.W(), dtype));
    w_hh.copy_(MatrixToTensor(w.U(), dtype));
    b_ih.copy_(ToTensor(Eigen::VectorXd(w.b()), dtype));
    b_hh.zero_();
    head->weight.copy_(MatrixToTensor(w.V(), dtype));
    head->bias.copy_(ToTensor(Eigen::VectorXd(w.d()), dtype));
  }

  // One step from (h, c) (each 1 x hidden): the new state and the head's output (1 x dim).
  std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> Step(const torch::Tensor& x,
                                                               const torch::Tensor& h,
                                                               const torch::Tensor& c) const {
    auto [h1, c1] = torch::lstm_cell(x, {h, c}, w_ih, w_hh, b_ih, b_hh);
    torch::Tensor y = torch::linear(h1, head->weight, head->bias);
    return {h1, c1, y};
  }
};

// ---------------------------------------------------------------------------------------
// The training step (loss eq. 7 over x_2..x_T, Adam with PyTorch's defaults = assistopt's).

struct TrainingBatch {
  std::vector<core::StepMatrix> episodes;  // for assistopt
  torch::Tensor inputs, targets;           // (T-1) x B x dim, float
};

TrainingBatch MakeTrainingBatch() {
  TrainingBatch b;
  core::Rng rng(3);
  b.episodes.assign(4, core::StepMatrix(150, 39));
  for (auto& e : b.episodes) {
    for (Eigen::Index i = 0; i < e.size(); ++i) e.data()[i] = rng.Normal();
    for (int t = 0; t < 150; ++t) e(t, 38) = rng.Uniform() < 0.2;
  }
  torch::Tensor all = torch::empty({150, 4, 39}, torch::kFloat);
  auto a = all.accessor<float, 3>();
  for (int k = 0; k < 4; ++k) {
    for (int t = 0; t < 150; ++t) {
      for (int i = 0; i < 39; ++i) a[t][k][i] = static_cast<float>(b.episodes[k](t, i));
    }
  }
  b.inputs = all.index({Slice(0, 149)}).contiguous();
  b.targets = all.index({Slice(1, 150)}).contiguous();
  return b;
}

torch::Tensor TrainingLoss(TorchModel& m, const core::Layout& layout, const core::LossWeights& w,
                           const TrainingBatch& b) {
  const torch::Tensor y = m.head->forward(std::get<0>(m.lstm->forward(b.inputs)));
  const auto s = Slice(layout.s().begin, layout.s().end());
  const auto u = Slice(layout.u().begin, layout.u().end());
  const int p = layout.p_index();
  namespace F = torch::nn::functional;
  return w.alpha_s * F::mse_loss(y.index({"...", s}), b.targets.index({"...", s})) +
         w.alpha_u * F::mse_loss(y.index({"...", u}), b.targets.index({"...", u})) +
         w.alpha_p *
             F::binary_cross_entropy_with_logits(y.index({"...", p}), b.targets.index({"...", p}));
}

// ---------------------------------------------------------------------------------------
// The control step (Algorithm 2 with nsgd, H = 1; core/control_objective.h).

struct ControlProblem {
  torch::Tensor h, c;         // the cached LSTM state after the history (1 x hidden)
  torch::Tensor s_n, p_prev;  // the current state (normalised) and p_{t-1}, 1 x s_dim, 1 x 1
  torch::Tensor u_inv_scale, u_bias;          // u_n = u_bias + u_inv_scale u
  torch::Tensor s_ref, u_ref;                 // normalised, on the masked entries, 1 x n
  int64_t s_begin = 0, s_count = 0;           // the masked s entries (one contiguous run, as here)
  double past_s = 0, past_u = 0, past_p = 0;  // the delta window's previous terms
  double past_cost = 0;                       // their share of eq. 12 (a constant in u)
  int n_past = 0;
  double beta_s = 1, beta_u = 1, beta_p = 1;
  torch::Tensor p_ref;  // 1 x 1
};

// eq. 12 at the physical control u (1 x u_dim), differentiable in u.
torch::Tensor ControlCost(const TorchModel& m, const core::Layout& layout, const ControlProblem& q,
                          const torch::Tensor& u, torch::Tensor* y_out) {
  namespace F = torch::nn::functional;
  const auto sum = F::MSELossFuncOptions(torch::kSum);
  const torch::Tensor u_n = torch::addcmul(q.u_bias, u, q.u_inv_scale);  // (u - offset) / scale
  const torch::Tensor x = torch::cat({q.s_n, u_n, q.p_prev}, 1);
  auto [h1, c1, y] = m.Step(x, q.h, q.c);
  const double n_items = q.n_past + 1;
  const double ns = n_items * static_cast<double>(q.s_count);
  const double nu = n_items * layout.u_dim();
  // softplus(z) - p_ref z, the BCE of the p logit.
  torch::Tensor cost = (q.beta_p / n_items) * F::binary_cross_entropy_with_logits(
                                                  y.narrow(1, layout.p_index(), 1), q.p_ref);
  if (ns > 0) {
    cost = cost + (q.beta_s / ns) * F::mse_loss(y.narrow(1, q.s_begin, q.s_count), q.s_ref, sum);
  }
  cost = cost + (q.beta_u / nu) *
                    F::mse_loss(y.narrow(1, layout.u().begin, layout.u().size), q.u_ref, sum);
  cost = cost + q.past_cost;
  if (y_out) *y_out = y;
  return cost;
}

// One Decide: `iterations` normalised-gradient steps from u0 inside [lo, hi], then the
// prediction at the chosen u. Returns p_pred; the chosen u in *u_out when non-null.
double ControlStep(const TorchModel& m, const core::Layout& layout, const ControlProblem& q,
                   const torch::Tensor& u0, double lo, double hi, int iterations, double epsilon,
                   torch::Tensor* u_out = nullptr) {
  torch::Tensor u = u0.clamp(lo, hi);
  for (int k = 0; k < iterations; ++k) {
    torch::Tensor v = u.detach().requires_grad_(true);
    const torch::Tensor cost = ControlCost(m, layout, q, v, nullptr);
    const torch::Tensor g = torch::autograd::grad({cost}, {v})[0];
    torch::NoGradGuard no_grad;
    const torch::Tensor norm = g.norm();
    if (norm.item<double>() == 0.0) break;
    u = (u - epsilon * g / norm).clamp_(lo, hi);
  }
  torch::NoGradGuard no_grad;
  torch::Tensor y;
  ControlCost(m, layout, q, u, &y);
  if (u_out) *u_out = u;
  return torch::sigmoid(y.select(1, layout.p_index())).item<double>();
}

// The benchmark's problem: a history of `history` steps from a zero state with random s
// and u = 0 (as BM_ControlStep commits), references u = 0.5 everywhere and s_obj = 0.
// The assistopt side of the same problem is returned through the out-parameters.
ControlProblem MakeControlProblem(const TorchModel& m, const core::AutoregressiveModel& model,
                                  int history, Eigen::VectorXd* s_out = nullptr,
                                  core::LstmState* state_out = nullptr,
                                  core::PredictionWindow* window_out = nullptr,
                                  core::ControlReferences* refs_out = nullptr) {
  const core::Layout& layout = model.layout();
  const auto dtype = torch::kDouble;
  core::Rng rng(4);
  Eigen::VectorXd s(layout.s_dim());
  core::LstmState state = model.InitialState(), next = state;
  core::PredictionWindow window;
  Eigen::VectorXd x(layout.dim()), y(layout.dim());
  for (int t = 0; t < history; ++t) {
    for (int i = 0; i < s.size(); ++i) s[i] = rng.Normal();
    x.setZero();
    x.head(layout.s_dim()) = s;
    core::LstmStep(model.weights(), model.ToInput(x), state, &next, &y);
    state = next;
    window.push_back(y);
    if (window.size() > 3) window.pop_front();
  }
  for (int i = 0; i < s.size(); ++i) s[i] = rng.Normal();
  core::ControlReferences refs = core::ControlReferences::None(layout);
  refs.u.setConstant(0.5);
  refs.u_mask.setConstant(true);
  refs.s_mask.tail(10).setConstant(true);

  ControlProblem q;
  q.h = ToTensor(state.h, dtype).view({1, -1});
  q.c = ToTensor(state.c, dtype).view({1, -1});
  const Eigen::VectorXd off = model.normalizer().offset(), sc = model.normalizer().scale();
  const Eigen::VectorXd s_n = (s - off.head(s.size())).cwiseQuotient(sc.head(s.size()));
  q.s_n = ToTensor(s_n, dtype).view({1, -1});
  q.p_prev = torch::zeros({1, 1}, dtype);
  const core::Range ur = layout.u();
  const Eigen::VectorXd u_inv_scale = sc.segment(ur.begin, ur.size).cwiseInverse();
  q.u_inv_scale = ToTensor(u_inv_scale, dtype).view({1, -1});
  q.u_bias =
      ToTensor(Eigen::VectorXd(-off.segment(ur.begin, ur.size).cwiseProduct(u_inv_scale)), dtype)
          .view({1, -1});
  std::vector<int64_t> s_idx;
  Eigen::VectorXd s_ref_n = (refs.s - off.head(s.size())).cwiseQuotient(sc.head(s.size()));
  Eigen::VectorXd s_ref_masked(s.size());
  for (int i = 0; i < s.size(); ++i) {
    if (refs.s_mask[i]) {
      s_ref_masked[static_cast<Eigen::Index>(s_idx.size())] = s_ref_n[i];
      s_idx.push_back(i);
    }
  }
  if (s_idx.empty() || s_idx.back() - s_idx.front() + 1 != static_cast<int64_t>(s_idx.size())) {
    throw std::invalid_argument("the torch control cost takes one contiguous run of s entries");
  }
  q.s_begin = s_idx.front();
  q.s_count = static_cast<int64_t>(s_idx.size());
  q.s_ref =
      ToTensor(Eigen::VectorXd(s_ref_masked.head(static_cast<Eigen::Index>(s_idx.size()))), dtype);
  const Eigen::VectorXd u_ref_n =
      (refs.u - off.segment(ur.begin, ur.size)).cwiseQuotient(sc.segment(ur.begin, ur.size));
  q.u_ref = ToTensor(u_ref_n, dtype);
  q.n_past = std::min<int>(3, static_cast<int>(window.size()));
  for (int k = 0; k < q.n_past; ++k) {
    const Eigen::VectorXd& w = window[window.size() - 1 - k];
    for (int64_t i : s_idx) q.past_s += std::pow(w[i] - s_ref_n[i], 2);
    for (int i = 0; i < ur.size; ++i) q.past_u += std::pow(w[ur.begin + i] - u_ref_n[i], 2);
    q.past_p += core::Softplus(w[layout.p_index()]) - refs.p * w[layout.p_index()];
  }
  const double n_items = q.n_past + 1;
  q.past_cost = q.beta_p * q.past_p / n_items + q.beta_s * q.past_s / (n_items * q.s_count) +
                q.beta_u * q.past_u / (n_items * ur.size);
  q.p_ref = torch::full({1, 1}, refs.p, dtype);
  q.s_ref = q.s_ref.view({1, -1});
  q.u_ref = q.u_ref.view({1, -1});
  (void)m;
  if (s_out) *s_out = s;
  if (state_out) *state_out = state;
  if (window_out) *window_out = window;
  if (refs_out) *refs_out = refs;
  return q;
}

// ---------------------------------------------------------------------------------------
// The self-check: the peer computes what assistopt computes, and it learns.

bool Near(double a, double b, double tol) {
  return std::abs(a - b) <= tol * std::max(1.0, std::max(std::abs(a), std::abs(b)));
}

// Long on purpose (~100 lines): three checks of the peer against assistopt (model step,
// training loss, control cost and gradient) that share one model and its weights.
bool SelfCheck(std::string* why) {
  auto fail = [&](const std::string& what) {
    *why = what;
    return false;
  };
  // 1. The model step, in double: 20 steps from zero, output dim 39.
  {
    const core::AutoregressiveModel model = MakeModel(39);
    const TorchModel tm(model, torch::kDouble);
    torch::InferenceMode guard;
    core::Rng rng(2);
    core::LstmState a = model.InitialState(), b = a;
    torch::Tensor h = torch::zeros({1, 39}, torch::kDouble), c = h.clone();
    Eigen::VectorXd x(39), y(39);
    double worst = 0.0;
    for (int t = 0; t < 20; ++t) {
      for (int i = 0; i < 39; ++i) x[i] = rng.Normal();
      core::LstmStep(model.weights(), x, a, &b, &y);
      std::swap(a, b);
      auto [h1, c1, ty] = tm.Step(ToTensor(x, torch::kDouble).view({1, -1}), h, c);
      h = h1;
      c = c1;
      if (ty.size(1) != 39)
        return fail("the torch model's output has " + std::to_string(ty.size(1)) +
                    " entries, not 39");
      worst = std::max(worst, (ToEigen(ty) - y).cwiseAbs().maxCoeff());
    }
    if (!(worst < 1e-10))
      return fail("model step differs from assistopt's by " + std::to_string(worst));
    std::fprintf(stderr, "self-check: model step, 20 steps: |torch - assistopt| <= %.1e\n", worst);
  }
  // 2. The training loss and 10 Adam steps, in float, from the same weights.
  {
    core::AutoregressiveModel model = MakeModel(39);
    TorchModel tm(model, torch::kFloat);
    const TrainingBatch batch = MakeTrainingBatch();
    std::vector<const core::StepMatrix*> ptrs;
    for (const auto& e : batch.episodes) ptrs.push_back(&e);
    core::TrainerOptions options;
    core::BatchTrainer trainer(&model, options);
    std::vector<torch::Tensor> params = tm.lstm->parameters();
    for (const auto& p : tm.head->parameters()) params.push_back(p);
    torch::optim::Adam adam(params, torch::optim::AdamOptions(options.adam.learning_rate)
                                        .betas({options.adam.beta1, options.adam.beta2})
                                        .eps(options.adam.epsilon));
    double first = 0.0, last = 0.0, worst = 0.0;
    for (int k = 0; k < 10; ++k) {
      const double ours = trainer.Step(ptrs, nullptr).total;
      adam.zero_grad();
      torch::Tensor loss = TrainingLoss(tm, model.layout(), options.loss, batch);
      loss.backward();
      adam.step();
      const double theirs = loss.item<double>();
      if (k == 0) first = theirs;
      last = theirs;
      worst = std::max(worst, std::abs(ours - theirs) / ours);
      if (!Near(ours, theirs, 1e-3)) {
        return fail("training loss at Adam step " + std::to_string(k) + ": torch " +
                    std::to_string(theirs) + ", assistopt " + std::to_string(ours));
      }
    }
    if (!(last < first)) return fail("the torch training loss did not decrease over 10 Adam steps");
    std::fprintf(stderr,
                 "self-check: training loss %.5f -> %.5f over 10 Adam steps, relative "
                 "|torch - assistopt| <= %.1e\n",
                 first, last, worst);
  }
  // 3. The control objective's cost and gradient (with the delta window) and the 5 steps.
  {
    const core::AutoregressiveModel model = MakeModel(39);
    const TorchModel tm(model, torch::kDouble);
    Eigen::VectorXd s;
    core::LstmState state;
    core::PredictionWindow window;
    core::ControlReferences refs;
    const ControlProblem q = MakeControlProblem(tm, model, 50, &s, &state, &window, &refs);
    core::ControlObjective objective(model, core::ControlObjectiveOptions{});
    objective.Reset(state, s, 0.0, refs, window);
    core::Rng rng(5);
    Eigen::VectorXd u(14), grad(14);
    for (int i = 0; i < 14; ++i) u[i] = rng.Uniform(-1.0, 1.0);
    double cost = 0.0;
    objective.Evaluate(u.data(), &cost, grad.data());
    torch::Tensor tu = ToTensor(u, torch::kDouble).view({1, -1}).requires_grad_(true);
    const torch::Tensor tcost = ControlCost(tm, model.layout(), q, tu, nullptr);
    const Eigen::VectorXd tgrad = ToEigen(torch::autograd::grad({tcost}, {tu})[0]);
    const double grad_err = (tgrad - grad).norm() / grad.norm();
    if (!Near(tcost.item<double>(), cost, 1e-10) || !(grad_err < 1e-9)) {
      return fail("control cost " + std::to_string(tcost.item<double>()) + " vs " +
                  std::to_string(cost) + ", gradient relative error " + std::to_string(grad_err));
    }
    torch::Tensor u_final;
    ControlStep(tm, model.layout(), q, tu.detach(), -2.0, 2.0, 5, 0.01, &u_final);
    torch::NoGradGuard no_grad;
    const double after = ControlCost(tm, model.layout(), q, u_final, nullptr).item<double>();
    if (!(after < cost)) return fail("5 nsgd steps did not lower the control cost");
    std::fprintf(stderr,
                 "self-check: control cost and gradient agree (gradient relative error %.1e); "
                 "5 steps: %.6f -> %.6f\n",
                 grad_err, cost, after);
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// The benchmarks (names and arguments as in core_bench.cc).

void ModelStep(benchmark::State& state, torch::Dtype dtype) {
  const core::AutoregressiveModel model = MakeModel(static_cast<int>(state.range(0)));
  const TorchModel tm(model, dtype);
  torch::InferenceMode guard;
  core::Rng rng(2);
  Eigen::VectorXd xe(model.dim());
  for (int i = 0; i < model.dim(); ++i) xe[i] = rng.Normal();
  const torch::Tensor x = ToTensor(xe, dtype).view({1, -1});
  torch::Tensor h = torch::zeros({1, model.hidden()}, dtype), c = h.clone();
  for (auto _ : state) {
    auto [h1, c1, y] = tm.Step(x, h, c);
    h = std::move(h1);
    c = std::move(c1);
    benchmark::DoNotOptimize(y.data_ptr());
  }
  state.SetLabel("libtorch");
}

void BM_ModelStep(benchmark::State& state) { ModelStep(state, torch::kDouble); }
BENCHMARK(BM_ModelStep)->Arg(39)->Arg(7);

void BM_ModelStepFloat(benchmark::State& state) { ModelStep(state, torch::kFloat); }
BENCHMARK(BM_ModelStepFloat)->ArgNames({"dim", "kernel"})->Args({39, 0})->Args({7, 0});

void BM_TrainingStep(benchmark::State& state) {
  const core::AutoregressiveModel model = MakeModel(39);
  TorchModel tm(model, torch::kFloat);
  const TrainingBatch batch = MakeTrainingBatch();
  std::vector<torch::Tensor> params = tm.lstm->parameters();
  for (const auto& p : tm.head->parameters()) params.push_back(p);
  torch::optim::Adam adam(params, torch::optim::AdamOptions(1e-3));
  const core::LossWeights weights;
  for (auto _ : state) {
    adam.zero_grad();
    torch::Tensor loss = TrainingLoss(tm, model.layout(), weights, batch);
    loss.backward();
    adam.step();
    benchmark::DoNotOptimize(loss.data_ptr());
  }
}
BENCHMARK(BM_TrainingStep)->Unit(benchmark::kMicrosecond);

void BM_ControlStep(benchmark::State& state) {
  const core::AutoregressiveModel model = MakeModel(39);
  const TorchModel tm(model, torch::kDouble);
  const ControlProblem q = MakeControlProblem(tm, model, static_cast<int>(state.range(0)));
  const torch::Tensor u0 = torch::zeros({1, model.layout().u_dim()}, torch::kDouble);
  for (auto _ : state) {
    benchmark::DoNotOptimize(ControlStep(tm, model.layout(), q, u0, -2.0, 2.0, 5, 0.01));
  }
  state.SetLabel("libtorch");
}
BENCHMARK(BM_ControlStep)
    ->ArgNames({"history", "H"})
    ->Args({1, 1})
    ->Args({50, 1})
    ->Args({150, 1})
    ->Args({200, 1})
    ->Unit(benchmark::kMicrosecond);

// The BLAS library this process loaded (LibTorch's products go through it).
std::string LoadedBlas() {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  while (std::getline(maps, line)) {
    const auto at = line.find('/');
    if (at == std::string::npos) continue;
    const std::string path = line.substr(at);
    if (path.find("blas") != std::string::npos || path.find("mkl") != std::string::npos)
      return path;
  }
  return "none loaded";
}

}  // namespace
}  // namespace assistopt

int main(int argc, char** argv) {
  // One thread: intra-op (OpenMP) and inter-op pools, before any tensor work.
  at::set_num_interop_threads(1);
  torch::set_num_threads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::string why;
  if (!assistopt::SelfCheck(&why)) {
    std::fprintf(stderr, "self-check failed: %s\n", why.c_str());
    return 1;
  }
  benchmark::AddCustomContext("libtorch", TORCH_VERSION);
  benchmark::AddCustomContext("libtorch_threads",
                              std::to_string(torch::get_num_threads()) + " intra-op, " +
                                  std::to_string(at::get_num_interop_threads()) + " inter-op");
  benchmark::AddCustomContext("blas", assistopt::LoadedBlas());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
