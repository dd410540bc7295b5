// See statics_problem.hpp; the equations are in mc_gym/planning/ik_statics.py and
// mc_gym/planning/contact_terms.py (chapter §3.2, constraints 1-4, eq. 24-25).
#include "statics_problem.hpp"

#include "collision_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/kinematics.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/spatial.hpp>

namespace mc_gym {

namespace {

// -R [e_z]x: the rate of a frame's z axis from its angular velocity (local frame).
Eigen::Matrix3d normal_rate(const Eigen::Matrix3d& R) {
  Eigen::Matrix3d skew_z;
  skew_z << 0.0, -1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  return -R * skew_z;
}

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

double positive_max(const Eigen::VectorXd& values) {
  return values.size() ? std::max(0.0, values.maxCoeff()) : 0.0;
}

double positive_sum(const Eigen::VectorXd& values) { return values.cwiseMax(0.0).sum(); }

// The rows of a list of blocks stacked, ``width`` columns.
template <class Vectors, class Matrices>
void stack(const Vectors& values, const Matrices& rows, bool with_jacobians, Eigen::Index width,
           Eigen::VectorXd& out_values, RowMatrix& out_rows) {
  Eigen::Index count = 0;
  for (const auto& v : values) count += v.size();
  out_values.resize(count);
  out_rows.setZero(with_jacobians ? count : 0, width);
  Eigen::Index at = 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    const Eigen::Index size = values[i].size();
    out_values.segment(at, size) = values[i];
    if (with_jacobians) out_rows.block(at, 0, size, rows[i].cols()) = rows[i];
    at += size;
  }
}

}  // namespace

StaticsProblem::StaticsProblem(const pinocchio::Model& model, pinocchio::Data& data,
                               std::vector<ContactRows> terms, int nf, bool statics,
                               double weight, Eigen::VectorXd tau_max,
                               Eigen::VectorXd joint_lower, Eigen::VectorXd joint_upper,
                               double area_floor, ObjectiveTerms objective)
    : model_(model),
      data_(data),
      terms_(std::move(terms)),
      nv_(model.nv),
      nf_(nf),
      statics_(statics),
      weight_(weight),
      tau_max_(std::move(tau_max)),
      joint_lower_(std::move(joint_lower)),
      joint_upper_(std::move(joint_upper)),
      area_floor_(area_floor),
      objective_(std::move(objective)),
      fext_(model.njoints, pinocchio::Force::Zero()),
      torque_dq_(model.nv, model.nv),
      joint_jacobian_(6, model.nv) {
  for (const auto& term : terms_) {
    if (term.force_start >= 0 &&
        std::find(loaded_joints_.begin(), loaded_joints_.end(), term.joint) ==
            loaded_joints_.end())
      loaded_joints_.push_back(term.joint);
  }
}

Eigen::Matrix<double, 6, Eigen::Dynamic> StaticsProblem::surface_jacobian(
    const ContactRows& term) {
  joint_jacobian_.setZero();
  pinocchio::getJointJacobian(model_, data_, term.joint, pinocchio::LOCAL, joint_jacobian_);
  return term.joint_to_surface * joint_jacobian_;
}

Evaluation StaticsProblem::evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                                    const Eigen::Ref<const Eigen::VectorXd>& phi,
                                    bool with_jacobians) {
  if (with_jacobians)
    pinocchio::computeJointJacobians(model_, data_, q);  // kinematics included
  else
    pinocchio::forwardKinematics(model_, data_, q);
  Evaluation out;
  eq_values_.clear();
  eq_rows_.clear();
  std::vector<Eigen::VectorXd> ineq;
  std::vector<Eigen::MatrixXd> ineq_jac;
  geometry(out, ineq, ineq_jac, with_jacobians);
  Eigen::Index outside_start = 0, outside_size = 0;  // the collision rows, out of the merit
  if (collisions_ != nullptr && with_jacobians) {
    // Only at linearisation points: the QP keeps the step out of collision, the
    // success test checks the result, and line-search points skip the narrow phase.
    auto [g, G] = collisions_->rows(data_, true);
    for (const auto& v : ineq) outside_start += v.size();
    outside_size = g.size();
    out.violations.emplace_back("collisions", positive_max(g));
    ineq.push_back(std::move(g));
    ineq_jac.push_back(std::move(G));
  }
  if (statics_) statics(out, ineq, ineq_jac, q, phi, with_jacobians);
  // Friction pyramids, linear in phi: F f_i <= 0 at every vertex; and a contact's least
  // normal force on a support with points, f_min - sum_i f_i,z <= 0 (z the contact
  // frame's normal).
  const Eigen::Index width = nv_ + nf_;
  double friction = 0.0;
  for (const auto& term : terms_) {
    if (term.force_start < 0 || term.face.rows() == 0) continue;
    const Eigen::Index vertices = term.wrench_map.cols() / 3, faces = term.face.rows();
    const bool least = term.least_force > 0.0;
    Eigen::VectorXd values(vertices * faces + (least ? 1 : 0));
    Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(with_jacobians ? values.size() : 0, width);
    for (Eigen::Index i = 0; i < vertices; ++i) {
      const Eigen::Vector3d force = phi.segment<3>(term.force_start + 3 * i);
      values.segment(i * faces, faces) = term.face * force;
      if (with_jacobians)
        rows.block(i * faces, nv_ + term.force_start + 3 * i, faces, 3) = term.face;
    }
    if (least) {
      const Eigen::Index row = vertices * faces;
      values(row) = term.least_force;
      for (Eigen::Index i = 0; i < vertices; ++i) {
        values(row) -= phi(term.force_start + 3 * i + 2);
        if (with_jacobians) rows(row, nv_ + term.force_start + 3 * i + 2) = -1.0;
      }
    }
    friction = std::max(friction, positive_max(values));
    out.merit_violation += positive_sum(values);
    ineq.push_back(std::move(values));
    ineq_jac.push_back(std::move(rows));
  }
  out.violations.emplace_back("friction", friction);
  if (has_feet_) foot_separation(out, ineq, ineq_jac, with_jacobians);
  const Eigen::VectorXd joints = q.tail(model_.nq - 7);  // the actuated joints, as the box
  const double beyond = std::max(
      0.0, std::max((joint_lower_ - joints).maxCoeff(), (joints - joint_upper_).maxCoeff()));
  out.violations.emplace_back("joint limits", beyond);
  stack(eq_values_, eq_rows_, with_jacobians, width, out.eq, out.eq_jac);
  stack(ineq, ineq_jac, with_jacobians, width, out.ineq, out.ineq_jac);
  out.in_merit.setOnes(out.ineq.size());
  out.in_merit.segment(outside_start, outside_size).setZero();
  objective(out, q, phi, with_jacobians);
  return out;
}

// g = w - (c_l - c_r).y_b <= 0, y_b the base's lateral axis; its gradient
// -y_b^T (J_cl - J_cr) - (y_b x d)^T Jw_b (mc_gym/planning/foot_separation.py).
void StaticsProblem::foot_separation(Evaluation& out, std::vector<Eigen::VectorXd>& ineq,
                                     std::vector<Eigen::MatrixXd>& ineq_jac,
                                     bool with_jacobians) {
  Eigen::Vector3d centres[2];
  for (int k = 0; k < 2; ++k) centres[k] = data_.oMi[feet_.joints[k]].act(feet_.centres[k]);
  const Eigen::Vector3d offset = centres[0] - centres[1];
  const Eigen::Vector3d lateral = data_.oMi[feet_.base].rotation().col(1);
  Eigen::VectorXd value(1);
  value(0) = feet_.separation - lateral.dot(offset);
  out.violations.emplace_back("foot separation", positive_max(value));
  out.merit_violation += positive_sum(value);
  Eigen::MatrixXd row = Eigen::MatrixXd::Zero(with_jacobians ? 1 : 0, nv_ + nf_);
  if (with_jacobians) {
    for (int k = 0; k < 2; ++k) {
      joint_jacobian_.setZero(6, nv_);
      pinocchio::getJointJacobian(model_, data_, feet_.joints[k], pinocchio::LOCAL_WORLD_ALIGNED,
                                  joint_jacobian_);
      const Eigen::Vector3d arm = centres[k] - data_.oMi[feet_.joints[k]].translation();
      const double sign = k == 0 ? -1.0 : 1.0;  // d = c_l - c_r
      row.leftCols(nv_) += sign * lateral.transpose() *
                           (joint_jacobian_.topRows<3>() - skew(arm) * joint_jacobian_.bottomRows<3>());
    }
    joint_jacobian_.setZero(6, nv_);
    pinocchio::getJointJacobian(model_, data_, feet_.base, pinocchio::LOCAL_WORLD_ALIGNED,
                                joint_jacobian_);
    row.leftCols(nv_) -= lateral.cross(offset).transpose() * joint_jacobian_.bottomRows<3>();
  }
  ineq.push_back(std::move(value));
  ineq_jac.push_back(std::move(row));
}

void StaticsProblem::geometry(Evaluation& out, std::vector<Eigen::VectorXd>& ineq,
                              std::vector<Eigen::MatrixXd>& ineq_jac, bool with_jacobians) {
  double geometry = 0.0, area = area_floor_;
  for (const auto& term : terms_) {
    const pinocchio::SE3 T = data_.oMi[term.joint] * term.in_joint;
    Eigen::Matrix<double, 6, Eigen::Dynamic> J;
    if (with_jacobians) J = surface_jacobian(term);
    const Eigen::Vector3d n = term.axes.col(2);
    if (term.placed && term.rolling) {  // R*^T (p - p*) = 0 and n.z + c <= 0
      const Eigen::Matrix3d& R = T.rotation();
      const Eigen::Vector3d residual = term.target_inverse.act(T.translation());
      geometry = std::max(geometry, residual.cwiseAbs().maxCoeff());
      out.merit_violation += residual.cwiseAbs().sum();
      eq_values_.push_back(residual);
      Eigen::VectorXd tilt(1);
      tilt(0) = n.dot(R.col(2)) + term.tilt_cosine;
      Eigen::MatrixXd tilt_row(with_jacobians ? 1 : 0, nv_);
      if (with_jacobians) {
        eq_rows_.push_back(term.target_inverse.rotation() * R * J.topRows<3>());
        tilt_row = n.transpose() * normal_rate(R) * J.bottomRows<3>();
      }
      area = std::max(area, positive_max(tilt));
      out.merit_violation += positive_sum(tilt);
      ineq.push_back(std::move(tilt));
      ineq_jac.push_back(std::move(tilt_row));
      continue;
    }
    if (term.placed) {  // log6(T*^-1 T) = 0, Jacobian Jlog6 J_r
      const pinocchio::SE3 error = term.target_inverse * T;
      const Eigen::Matrix<double, 6, 1> residual = pinocchio::log6(error).toVector();
      geometry = std::max(geometry, residual.cwiseAbs().maxCoeff());
      out.merit_violation += residual.cwiseAbs().sum();
      eq_values_.push_back(residual);
      if (with_jacobians) {
        Eigen::Matrix<double, 6, 6> Jlog;
        pinocchio::Jlog6(error, Jlog);
        eq_rows_.push_back(Jlog * J);
      }
      continue;
    }
    // Free: coplanar and facing, n.(p - c) = t.z = b.z = 0; inside, n.z <= 0. A rolling
    // pad: n.(p - c) = 0 alone; its centre inside, n.z + c <= 0.
    const Eigen::Matrix3d& R = T.rotation();
    const Eigen::Vector3d t = term.axes.col(0), b = term.axes.col(1);
    const Eigen::Vector3d z = R.col(2);
    const Eigen::Index held = term.rolling ? 1 : 3;
    Eigen::VectorXd residual(held);
    residual(0) = n.dot(T.translation() - term.center);
    if (!term.rolling) residual.tail<2>() << t.dot(z), b.dot(z);
    geometry = std::max(geometry, residual.cwiseAbs().maxCoeff());
    out.merit_violation += residual.cwiseAbs().sum();
    Eigen::Matrix3Xd d_normal;
    if (with_jacobians) {
      d_normal = normal_rate(R) * J.bottomRows<3>();
      Eigen::MatrixXd rows(held, nv_);
      rows.row(0) = n.transpose() * R * J.topRows<3>();
      if (!term.rolling) {
        rows.row(1) = t.transpose() * d_normal;
        rows.row(2) = b.transpose() * d_normal;
      }
      eq_rows_.push_back(std::move(rows));
    }
    eq_values_.push_back(std::move(residual));
    const Eigen::Index sides = term.outward.rows(), points = term.points.cols();
    const Eigen::Matrix<double, 3, 2> E = term.axes.leftCols<2>();
    Eigen::VectorXd values(sides * points + 1);
    Eigen::MatrixXd rows(with_jacobians ? values.size() : 0, nv_);
    for (Eigen::Index i = 0; i < points; ++i) {
      const Eigen::Vector3d s = term.points.col(i);
      const Eigen::Vector2d xy = E.transpose() * (T.translation() + R * s - term.center);
      values.segment(i * sides, sides) = term.outward * xy - term.offsets;
      if (with_jacobians) {
        const Eigen::Matrix3Xd d_world = R * (J.topRows<3>() - skew(s) * J.bottomRows<3>());
        rows.middleRows(i * sides, sides) = term.outward * E.transpose() * d_world;
      }
    }
    values(sides * points) = n.dot(z) + term.tilt_cosine;
    if (with_jacobians) rows.row(sides * points) = n.transpose() * d_normal;
    area = std::max(area, positive_max(values));
    out.merit_violation += positive_sum(values);
    ineq.push_back(std::move(values));
    ineq_jac.push_back(std::move(rows));
  }
  out.violations.emplace_back("contact geometry", geometry);
  out.violations.emplace_back("contact area", area);
}

void StaticsProblem::statics(Evaluation& out, std::vector<Eigen::VectorXd>& ineq,
                             std::vector<Eigen::MatrixXd>& ineq_jac,
                             const Eigen::Ref<const Eigen::VectorXd>& q,
                             const Eigen::Ref<const Eigen::VectorXd>& phi, bool with_jacobians) {
  // tau_s = g(q) - sum J^T f: the forces as one spatial force per joint (joint frame).
  for (int joint : loaded_joints_) fext_[joint].setZero();
  for (const auto& term : terms_) {
    if (term.force_start < 0) continue;
    const Eigen::Matrix<double, 6, 1> wrench =
        term.wrench_map * phi.segment(term.force_start, term.wrench_map.cols());
    fext_[term.joint] += pinocchio::Force(wrench);
  }
  const Eigen::VectorXd tau = pinocchio::computeStaticTorque(model_, data_, q, fext_);
  Eigen::MatrixXd jacobian;
  if (with_jacobians) {
    torque_dq_.setZero();
    pinocchio::computeStaticTorqueDerivatives(model_, data_, q, fext_, torque_dq_);
    jacobian.setZero(nv_, nv_ + nf_);
    jacobian.leftCols(nv_) = torque_dq_;
    for (const auto& term : terms_) {  // d tau / d phi = -J^T (the forces' joint wrench)
      if (term.force_start < 0) continue;
      joint_jacobian_.setZero();
      pinocchio::getJointJacobian(model_, data_, term.joint, pinocchio::LOCAL, joint_jacobian_);
      jacobian.middleCols(nv_ + term.force_start, term.wrench_map.cols()) =
          -joint_jacobian_.transpose() * term.wrench_map;
    }
  }
  // Newton-Euler balance of the base, in units of the weight.
  const Eigen::VectorXd balance = tau.head<6>() / weight_;
  out.merit_violation += balance.cwiseAbs().sum();
  eq_values_.push_back(balance);
  if (with_jacobians) eq_rows_.push_back(jacobian.topRows<6>() / weight_);
  // |tau_joints| <= tau_max as mirrored rows: upper, then lower.
  const Eigen::Index joints = nv_ - 6;
  const Eigen::VectorXd torque = tau.tail(joints);
  Eigen::Index start = 0;
  for (const auto& v : ineq) start += v.size();
  ineq.push_back(torque - tau_max_);
  ineq.push_back(-torque - tau_max_);
  out.merit_violation += positive_sum(ineq[ineq.size() - 2]) + positive_sum(ineq.back());
  if (with_jacobians) {
    ineq_jac.push_back(jacobian.bottomRows(joints));
    ineq_jac.push_back(-jacobian.bottomRows(joints));
  }
  out.mirrored.resize(joints, 2);
  for (Eigen::Index i = 0; i < joints; ++i) {
    out.mirrored(i, 0) = static_cast<int>(start + i);
    out.mirrored(i, 1) = static_cast<int>(start + joints + i);
  }
  out.violations.emplace_back("static equilibrium", tau.head<6>().cwiseAbs().maxCoeff() / weight_);
  out.violations.emplace_back("torque limits",
                              positive_max(torque.cwiseAbs() - tau_max_));
}

Eigen::Vector3d StaticsProblem::pose_on_surface(int index, Eigen::Matrix3Xd* jacobian) {
  const ContactRows& term = terms_[index];
  const pinocchio::SE3 T = data_.oMi[term.joint] * term.in_joint;
  const Eigen::Vector3d t = term.axes.col(0), b = term.axes.col(1), n = term.axes.col(2);
  const Eigen::Vector3d offset = T.translation() - term.center, x = T.rotation().col(0);
  Eigen::Vector3d pose(t.dot(offset), b.dot(offset), std::atan2(b.dot(x), t.dot(x)));
  if (jacobian != nullptr) {  // rows of t.o, b.o and the rate about the normal
    const Eigen::Matrix<double, 6, Eigen::Dynamic> J = surface_jacobian(term);
    jacobian->resize(3, nv_);
    jacobian->topRows<2>() = term.axes.leftCols<2>().transpose() * T.rotation() * J.topRows<3>();
    jacobian->row(2) = n.transpose() * T.rotation() * J.bottomRows<3>();
  }
  return pose;
}

void StaticsProblem::objective(Evaluation& out, const Eigen::Ref<const Eigen::VectorXd>& q,
                               const Eigen::Ref<const Eigen::VectorXd>& phi,
                               bool with_jacobians) {
  // alpha ||q - q_guide||_W^2 + beta ||pose - target||^2 + gamma ||phi||^2 (eq. 24-25)
  const ObjectiveTerms& o = objective_;
  const Eigen::VectorXd r = pinocchio::difference(model_, o.q_guide, q);
  out.cost = r.dot(o.weights.cwiseProduct(r)) + o.gamma * phi.squaredNorm();
  Eigen::Vector3d error = Eigen::Vector3d::Zero();
  Eigen::Matrix3Xd pose_rows;
  if (o.target_term >= 0) {
    error = pose_on_surface(o.target_term, with_jacobians ? &pose_rows : nullptr) - o.target;
    const double turn = 2.0 * M_PI;
    error(2) -= turn * std::floor((error(2) + M_PI) / turn);  // into [-pi, pi)
    out.cost += o.beta * error.squaredNorm();
  }
  if (!with_jacobians) return;
  out.cost_grad.resize(nv_ + nf_);
  out.cost_grad.head(nv_) = 2.0 * o.weights.cwiseProduct(r);
  out.cost_grad.tail(nf_) = 2.0 * o.gamma * phi;
  out.cost_hess = o.base_hessian;
  if (o.target_term >= 0) {  // Gauss-Newton
    out.cost_grad.head(nv_) += 2.0 * o.beta * pose_rows.transpose() * error;
    out.cost_hess.topLeftCorner(nv_, nv_) += 2.0 * o.beta * pose_rows.transpose() * pose_rows;
  }
}

}  // namespace mc_gym
