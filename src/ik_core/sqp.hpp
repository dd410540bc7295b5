// The SQP of the IK-and-statics solver: trust region, QP steps, ℓ1 merit with
// backtracking, restoration steps and the stall rule (mc_gym.planning.ik_statics
// documents the iteration; chapter §3.2).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "daqp_step.hpp"
#include "statics_problem.hpp"

namespace mc_gym {

// The settings of IKStaticsConfig the iteration reads (IKStaticsProblem.sqp passes
// the config's; their meaning and defaults are documented there).
struct SqpSettings {
  int max_iterations;
  double trust_radius;
  double step_tol;
  double cost_tol;
  int stall_iterations;
  double stall_ratio;
  // The constraint families and their tolerances, in the order a failure names them.
  std::vector<std::pair<std::string, double>> tolerances;
  bool compiled_qp;  // DAQP here; otherwise every step through `QpFunction`
};

// A QP step from elsewhere (another QP solver through qpsolvers, in Python): the
// evaluation, its gradient (zero for a restoration step), the bounds on the step and
// whether only the elastic QP is asked for (the compiled one failed).
using QpFunction = std::function<QpStep(const Evaluation&, const Eigen::VectorXd& gradient,
                                        const Eigen::VectorXd& lower,
                                        const Eigen::VectorXd& upper, bool elastic)>;

struct SqpOutcome {
  Eigen::VectorXd q, phi;
  int iterations = 0;
  bool success = false;
  std::string reason;  // why it failed, "" on success
  Evaluation evaluation;  // at (q, phi), with Jacobians
};

class Sqp {
 public:
  static constexpr double kMeritWeight = 100.0;  // the ℓ1 merit's initial penalty
  static constexpr double kPenaltyMargin = 1.1;  // kept this factor above the multipliers

  Sqp(StaticsProblem& problem, SqpSettings settings, QpFunction fallback);

  // From (q, phi) to a feasible point, or the reason there is none.
  SqpOutcome solve(Eigen::VectorXd q, Eigen::VectorXd phi);

  // The constraint families beyond their tolerances ("name violated by v; ..."), or "".
  std::string infeasible(const Evaluation& e) const;

  // Box on [dq, dphi]: the trust region, the joint limits, the force bound.
  std::pair<Eigen::VectorXd, Eigen::VectorXd> step_bounds(const Eigen::VectorXd& q,
                                                          double radius) const;

 private:
  // q ⊕ dq, projected on the joint box.
  Eigen::VectorXd integrate(const Eigen::VectorXd& q, const Eigen::VectorXd& dq) const;
  // The QP step (DAQP, else the fallback); the gradient is zero for a restoration.
  QpStep step(const Evaluation& e, const Eigen::VectorXd& gradient,
              const std::pair<Eigen::VectorXd, Eigen::VectorXd>& bounds);
  double merit(const Evaluation& e) const { return e.cost + penalty_ * e.merit_violation; }
  void raise_penalty(const Evaluation& e, const Eigen::VectorXd& multipliers);
  bool restore(const Evaluation& e, Eigen::VectorXd& q, Eigen::VectorXd& phi,
               const std::pair<Eigen::VectorXd, Eigen::VectorXd>& bounds, Evaluation& out);

  StaticsProblem& problem_;
  SqpSettings settings_;
  QpFunction fallback_;
  DaqpSteps daqp_;
  double penalty_ = kMeritWeight;
};

}  // namespace mc_gym
