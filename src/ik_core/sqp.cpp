// See sqp.hpp; the iteration is documented in mc_gym/planning/ik_statics.py.
#include "sqp.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <vector>

#include <pinocchio/algorithm/joint-configuration.hpp>

namespace mc_gym {

namespace {

constexpr double kForceBound = 1e3;  // |phi| bound in units of m g: keeps every QP bounded
constexpr double kMinRadius = 1e-4;  // [rad or m] smallest trust region before giving up
constexpr std::array<double, 4> kBacktracking{1.0, 0.5, 0.25, 0.125};
constexpr int kRestorationSteps = 3;  // feasibility steps tried on a stalled solve

}  // namespace

Sqp::Sqp(StaticsProblem& problem, SqpSettings settings, QpFunction fallback)
    : problem_(problem), settings_(settings), fallback_(std::move(fallback)) {}

std::string Sqp::infeasible(const Evaluation& e) const {
  std::string out;
  for (const auto& [name, tolerance] : settings_.tolerances) {
    for (const auto& [family, value] : e.violations) {
      if (family != name || !(value > tolerance)) continue;
      char text[96];
      std::snprintf(text, sizeof text, "%s violated by %.3g", name.c_str(), value);
      if (!out.empty()) out += "; ";
      out += text;
    }
  }
  return out;
}

std::pair<Eigen::VectorXd, Eigen::VectorXd> Sqp::step_bounds(const Eigen::VectorXd& q,
                                                             double radius) const {
  const Eigen::Index nv = problem_.model().nv, nf = problem_.nf(), joints = nv - 6;
  Eigen::VectorXd lower(nv + nf), upper(nv + nf);
  lower.head<6>().setConstant(-radius);
  upper.head<6>().setConstant(radius);
  lower.segment(6, joints) = (problem_.joint_lower() - q.tail(joints)).cwiseMax(-radius);
  upper.segment(6, joints) = (problem_.joint_upper() - q.tail(joints)).cwiseMin(radius);
  lower.tail(nf).setConstant(-kForceBound);
  upper.tail(nf).setConstant(kForceBound);
  return {std::move(lower), std::move(upper)};
}

Eigen::VectorXd Sqp::integrate(const Eigen::VectorXd& q, const Eigen::VectorXd& dq) const {
  Eigen::VectorXd moved = pinocchio::integrate(problem_.model(), q, dq);
  const Eigen::Index joints = problem_.joint_lower().size();
  moved.tail(joints) =
      moved.tail(joints).cwiseMax(problem_.joint_lower()).cwiseMin(problem_.joint_upper());
  return moved;
}

QpStep Sqp::step(const Evaluation& e, const Eigen::VectorXd& gradient,
                 const std::pair<Eigen::VectorXd, Eigen::VectorXd>& bounds) {
  if (!settings_.compiled_qp) return fallback_(e, gradient, bounds.first, bounds.second, false);
  QpStep out = daqp_.solve(e, gradient, bounds.first, bounds.second);
  if (!out.found && fallback_) out = fallback_(e, gradient, bounds.first, bounds.second, true);
  return out;
}

void Sqp::raise_penalty(const Evaluation& e, const Eigen::VectorXd& multipliers) {
  const Eigen::Index m_in = e.in_merit.size(), rows = m_in + e.eq.size();
  if (multipliers.size() != rows || rows == 0) return;
  double largest = 0.0;
  for (Eigen::Index i = 0; i < rows; ++i)
    if (i >= m_in || e.in_merit(i)) largest = std::max(largest, std::abs(multipliers(i)));
  penalty_ = std::max(penalty_, kPenaltyMargin * largest);
}

bool Sqp::restore(const Evaluation& e, Eigen::VectorXd& q, Eigen::VectorXd& phi,
                  const std::pair<Eigen::VectorXd, Eigen::VectorXd>& bounds, Evaluation& out) {
  const QpStep least = step(e, Eigen::VectorXd::Zero(e.cost_grad.size()), bounds);
  if (!least.found) return false;
  const Eigen::Index nv = problem_.model().nv;
  Eigen::VectorXd q_new = integrate(q, least.step.head(nv));
  Eigen::VectorXd phi_new = phi + least.step.tail(phi.size());
  Evaluation trial = problem_.evaluate(q_new, phi_new, true);
  if (!(trial.merit_violation < e.merit_violation)) return false;
  q = std::move(q_new);
  phi = std::move(phi_new);
  out = std::move(trial);
  return true;
}

SqpOutcome Sqp::solve(Eigen::VectorXd q, Eigen::VectorXd phi) {
  const Eigen::Index nv = problem_.model().nv;
  double radius = settings_.trust_radius;
  Evaluation e = problem_.evaluate(q, phi, true);
  std::string reason =
      "no convergence in " + std::to_string(settings_.max_iterations) + " iterations";
  int iterations = 0;
  std::vector<double> history;
  const auto stalled = [&] {
    const std::size_t window = settings_.stall_iterations;
    if (history.size() <= window || history.back() <= 0.0) return false;
    const double recent = *std::min_element(history.end() - window, history.end());
    const double before = *std::min_element(history.begin(), history.end() - window);
    return recent > settings_.stall_ratio * before;
  };
  const auto or_else = [](const std::string& text, const char* otherwise) {
    return text.empty() ? std::string(otherwise) : text;
  };
  while (iterations < settings_.max_iterations) {
    ++iterations;
    history.push_back(e.merit_violation);
    if (stalled()) {
      // The objective's pull holds the iterate a hair from feasibility: least-norm steps
      // onto the constraints.
      for (int k = 0; k < kRestorationSteps; ++k) {
        if (infeasible(e).empty()) break;
        if (!restore(e, q, phi, step_bounds(q, settings_.trust_radius), e)) break;
      }
      reason = "stalled: " + or_else(infeasible(e), "no progress");
      break;
    }
    const auto bounds = step_bounds(q, radius);
    const QpStep d = step(e, e.cost_grad, bounds);
    if (!d.found) {
      reason = "the QP subproblem failed: " + or_else(infeasible(e), "unknown");
      break;
    }
    // Converged: a feasible iterate whose step predicts a decrease below cost_tol.
    if (infeasible(e).empty()) {
      const double predicted =
          e.cost_grad.dot(d.step) + 0.5 * d.step.dot(e.cost_hess * d.step);
      if (-predicted < settings_.cost_tol) break;
    }
    if (d.has_multipliers) raise_penalty(e, d.multipliers);
    const double current = merit(e);
    bool decreased = false;
    double scale = 1.0;
    Eigen::VectorXd q_new, phi_new;
    for (const double s : kBacktracking) {
      scale = s;
      q_new = integrate(q, s * d.step.head(nv));
      phi_new = phi + s * d.step.tail(phi.size());
      // The merit needs no Jacobian (nor the collision rows, left to the QP).
      if (merit(problem_.evaluate(q_new, phi_new, false)) < current) {
        decreased = true;
        break;
      }
    }
    if (!decreased) {
      if (restore(e, q, phi, bounds, e)) continue;  // the cost blocked the merit
      if (radius > kMinRadius) {  // the model is poor at this scale: shrink the region
        radius *= 0.25;
        continue;
      }
      reason = "no step decreases the merit: " + or_else(infeasible(e), "stalled");
      break;
    }
    q = std::move(q_new);
    phi = std::move(phi_new);
    e = problem_.evaluate(q, phi, true);
    radius = scale == 1.0 ? std::min(settings_.trust_radius, 2.0 * radius) : 0.5 * radius;
    const bool small = scale * d.step.head(nv).norm() < settings_.step_tol;
    if (small && infeasible(e).empty()) break;
  }
  SqpOutcome out;
  const std::string final = infeasible(e);
  out.success = final.empty();
  out.reason = out.success ? "" : reason;
  out.q = std::move(q);
  out.phi = std::move(phi);
  out.iterations = iterations;
  out.evaluation = std::move(e);
  return out;
}

}  // namespace mc_gym
