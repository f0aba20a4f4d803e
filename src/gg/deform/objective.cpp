#include "gg/deform/objective.h"

#include <chrono>

#include <fmt/core.h>

#include "gg/core/errors.h"
#include "gg/core/parallel.h"

namespace gg {
namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

DeformObjective::DeformObjective(const JacobianDeformer& deformer, LossWeights weights)
    : deformer_(deformer), weights_(std::move(weights)) {}

void DeformObjective::add(std::unique_ptr<LossTerm> term) {
  if (!term) throw InvalidInputError("DeformObjective::add: null term");
  terms_.push_back(std::move(term));
}

double DeformObjective::value_and_gradient(const Eigen::Ref<const Eigen::MatrixXd>& P, int iteration,
                                           Rng& rng, Eigen::MatrixXd* grad_P, LossLog& log) {
  const Eigen::Index nF = deformer_.num_faces();
  const MatX3d V = deformer_.solve(P.topRows(3 * nF), P.row(3 * nF));
  return value_and_gradient(P, V, iteration, rng, grad_P, log);
}

double DeformObjective::value_and_gradient(const Eigen::Ref<const Eigen::MatrixXd>& P,
                                           const Eigen::Ref<const MatX3d>& V, int iteration,
                                           Rng& rng, Eigen::MatrixXd* grad_P, LossLog& log) {
  const Eigen::Index nF = deformer_.num_faces();
  if (P.rows() != 3 * nF + 1 || P.cols() != 3 || V.rows() != deformer_.num_vertices()) {
    throw InvalidInputError(fmt::format(
        "deform objective: expected P of {} by 3 and V of {} by 3, got {} by {} and {} by 3",
        3 * nF + 1, deformer_.num_vertices(), P.rows(), P.cols(), V.rows()));
  }
  const LossState state{V, P.topRows(3 * nF), iteration, &rng, &weights_};
  MatX3d* g = grad_P ? &g_ : nullptr;
  if (grad_P) grad_V_.setZero(V.rows(), 3);
  double total = 0.0;

  auto run = [&](LossTerm& term) {
    const auto t0 = Clock::now();
    total += term.value_and_gradient(state, g, log);
    seconds_[term.name()] += seconds_since(t0);
  };
  // Position terms: those that draw from the random stream run one after the other in their
  // order, concurrently with the others; values, logs and gradients are then combined in term
  // order, so the result is the same as evaluating them one by one (and with any thread count).
  std::vector<std::size_t> active;
  for (std::size_t i = 0; i < terms_.size(); ++i)
    if (terms_[i]->domain() == LossDomain::kPositions && terms_[i]->active(state)) active.push_back(i);
  term_grads_.resize(terms_.size());
  term_logs_.assign(terms_.size(), LossLog{});
  term_values_.assign(terms_.size(), 0.0);
  term_seconds_.assign(terms_.size(), 0.0);
  auto evaluate_where = [&](bool draws) {
    for (const std::size_t i : active) {
      if (terms_[i]->draws_random() != draws) continue;
      const auto t0 = Clock::now();
      term_values_[i] = terms_[i]->value_and_gradient(state, grad_P ? &term_grads_[i] : nullptr,
                                                      term_logs_[i]);
      term_seconds_[i] = seconds_since(t0);
    }
  };
  parallel_invoke([&] { evaluate_where(true); }, [&] { evaluate_where(false); });
  for (const std::size_t i : active) {
    total += term_values_[i];
    for (auto& [name, value] : term_logs_[i]) log[name] = value;
    seconds_[terms_[i]->name()] += term_seconds_[i];
    if (grad_P) grad_V_ += term_grads_[i];
  }
  if (grad_P) {
    const auto t0 = Clock::now();
    Eigen::RowVector3d grad_t;
    grad_P->resize(3 * nF + 1, 3);
    grad_P->topRows(3 * nF) = deformer_.backward(grad_V_, &grad_t);
    grad_P->row(3 * nF) = grad_t;
    seconds_["backward"] += seconds_since(t0);
  }
  for (const auto& term : terms_) {
    if (term->domain() != LossDomain::kJacobians || !term->active(state)) continue;
    run(*term);
    if (grad_P) grad_P->topRows(3 * nF) += g_;
  }
  return total;
}

}  // namespace gg
