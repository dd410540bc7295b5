// The QP step of the IK-and-statics SQP, by DAQP's C library (mc_gym.planning.ik_statics
// documents the step, its elastic form and the warm start).
#pragma once

#include <vector>

#include <Eigen/Core>

#include "statics_problem.hpp"

namespace mc_gym {

// A step d = [dq, dphi] and, for a plain (not elastic) step, the multipliers of the
// linearised rows: inequalities, then equalities.
struct QpStep {
  bool found = false;
  Eigen::VectorXd step;
  bool has_multipliers = false;
  Eigen::VectorXd multipliers;
};

// min ½ dᵀHd + gᵀd  s.t.  lower <= d <= upper, ineq + G d <= 0, eq + A d = 0, as DAQP's
// rows: the bounds on d, the inequality rows (a mirrored pair, |y| <= b, as one
// two-sided row), the equalities (sense 5: active, immutable). When those cannot hold together, the elastic step: the rows made soft
// (sense bit 8) with the reciprocal weight 1/w, the bounds hard. One object per solve:
// it carries from one QP to the next the active set (dual start) and whether the last
// plain QP was infeasible (the next step is then the elastic one at once).
class DaqpSteps {
 public:
  static constexpr double kElasticWeight = 1e6;

  // The step with `gradient` for g (the evaluation's, or zero for a restoration step);
  // found is false when DAQP fails on the elastic QP too.
  QpStep solve(const Evaluation& e, const Eigen::VectorXd& gradient,
               const Eigen::VectorXd& lower, const Eigen::VectorXd& upper);

  const Eigen::VectorXd& dual() const { return dual_; }

 private:
  bool solve_rows(bool soft, const Evaluation& e, const Eigen::VectorXd& gradient,
                  QpStep& out);

  RowMatrix rows_;
  Eigen::VectorXd upper_, lower_;
  Eigen::VectorXd dual_;  // the last QP's multipliers, DAQP's dual start for the next
  bool plain_infeasible_ = false;
  int n_ = 0, m_in_ = 0;  // m_in_: DAQP's inequality rows, a mirrored pair as one
  std::vector<int> kept_;  // the evaluation's inequality row of each DAQP row
  std::vector<int> partner_;  // per evaluation row: its mirrored lower row, or -1
};

}  // namespace mc_gym
