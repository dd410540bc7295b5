// See daqp_step.hpp.
#include "daqp_step.hpp"

#include <algorithm>
#include <cstdlib>

#include <api.h>

namespace mc_gym {

namespace {

constexpr double kNoBound = 1e30;  // DAQP's infinity
constexpr int kSoft = 8, kEquality = 5;  // sense bits: soft; active and immutable

}  // namespace

QpStep DaqpSteps::solve(const Evaluation& e, const Eigen::VectorXd& gradient,
                        const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  n_ = static_cast<int>(gradient.size());
  const int m_in = static_cast<int>(e.ineq.size());
  const Eigen::Index m_eq = e.eq.size();
  // A mirrored pair (y - b <= 0, -y - b <= 0) is one two-sided row -b <= y <= b: the
  // lower row's bound is its value's negation, y + G d >= ineq(lower).
  partner_.assign(m_in, -1);
  std::vector<bool> lower_row(m_in, false);
  for (Eigen::Index k = 0; k < e.mirrored.rows(); ++k) {
    partner_[e.mirrored(k, 0)] = e.mirrored(k, 1);
    lower_row[e.mirrored(k, 1)] = true;
  }
  kept_.clear();
  for (int i = 0; i < m_in; ++i)
    if (!lower_row[i]) kept_.push_back(i);
  m_in_ = static_cast<int>(kept_.size());
  const Eigen::Index m = n_ + m_in_ + m_eq;
  rows_.resize(m_in_ + m_eq, n_);
  upper_.resize(m);
  lower_.resize(m);
  upper_.head(n_) = upper;
  lower_.head(n_) = lower;
  for (int k = 0; k < m_in_; ++k) {
    const int i = kept_[k];
    rows_.row(k) = e.ineq_jac.row(i);
    upper_(n_ + k) = -e.ineq(i);
    lower_(n_ + k) = partner_[i] < 0 ? -kNoBound : e.ineq(partner_[i]);
  }
  rows_.bottomRows(m_eq) = e.eq_jac;
  upper_.tail(m_eq) = -e.eq;
  lower_.tail(m_eq) = -e.eq;
  QpStep out;
  const bool skip = plain_infeasible_;
  plain_infeasible_ = false;
  if (!skip) {
    if (solve_rows(false, e, gradient, out)) return out;
    plain_infeasible_ = true;
  }
  if (solve_rows(true, e, gradient, out)) out.has_multipliers = false;
  return out;
}

bool DaqpSteps::solve_rows(bool soft, const Evaluation& e, const Eigen::VectorXd& gradient,
                           QpStep& out) {
  const int m = static_cast<int>(upper_.size());
  std::vector<int> sense(m, 0);
  for (int i = n_ + m_in_; i < m; ++i) sense[i] = kEquality;
  if (soft)
    for (int i = n_; i < m; ++i) sense[i] |= kSoft;
  // DAQP may write into its matrices: it works on copies.
  RowMatrix H = e.cost_hess;
  Eigen::VectorXd g = gradient;
  Eigen::VectorXd x(n_), lambda(m);
  DAQPProblem qp{n_,           m,
                 n_,           H.data(),
                 g.data(),     rows_.size() ? rows_.data() : nullptr,
                 upper_.data(), lower_.data(),
                 sense.data(), nullptr,
                 0,            0};
  DAQPResult result{x.data(), lambda.data(), 0, 0, 0, 0, 0, 0, 0};
  if (dual_.size() == m) daqp_dual_init_active(&qp, dual_.data());
  if (!soft) {
    DAQPSettings settings;
    daqp_default_settings(&settings);
    daqp_quadprog(&result, &qp, &settings);
  } else {
    DAQPSettings settings;
    daqp_default_settings(&settings);
    DAQPWorkspace* work = static_cast<DAQPWorkspace*>(std::calloc(1, sizeof(DAQPWorkspace)));
    work->settings = &settings;  // DAQP's own: not freed with the workspace
    const bool ready = setup_daqp_main(&qp, work, nullptr, 0) >= 0;  // frees it on failure
    if (ready) {
      Eigen::VectorXd rho = Eigen::VectorXd::Zero(m);
      rho.tail(m - n_).setConstant(1.0 / kElasticWeight);
      daqp_set_soft_weights(work, rho.data(), rho.data(), nullptr, nullptr);
      daqp_solve(&result, work);
      work->settings = nullptr;
      free_daqp_workspace(work);
    }
    free_daqp_ldp(work);
    std::free(work);
    if (!ready) return false;
  }
  if (result.exitflag <= 0) return false;
  dual_ = lambda;
  out.found = true;
  out.step = x;
  out.has_multipliers = true;
  // Per inequality row of the evaluation (a two-sided row's multiplier on the side it
  // holds: positive on its upper bound), then the equalities.
  const Eigen::Index m_eq = m - n_ - m_in_;
  out.multipliers = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(partner_.size()) + m_eq);
  for (int k = 0; k < m_in_; ++k) {
    const int i = kept_[k];
    const double value = lambda(n_ + k);
    if (partner_[i] < 0) {
      out.multipliers(i) = value;
    } else {
      out.multipliers(i) = std::max(value, 0.0);
      out.multipliers(partner_[i]) = std::max(-value, 0.0);
    }
  }
  out.multipliers.tail(m_eq) = lambda.tail(m_eq);
  return true;
}

}  // namespace mc_gym
