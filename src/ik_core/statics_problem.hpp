// The IK-and-statics nonlinear program evaluated at (q, phi): constraint rows, their
// Jacobians and the objective (mc_gym.planning.ik_statics and contact_terms document
// the equations; chapter §3.2, constraints 1-5, eq. 24-25).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <pinocchio/multibody.hpp>

namespace mc_gym {

class CollisionPairs;

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Matrix6X = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// One contact of the problem (mc_gym.planning.contact_terms.ContactTerm).
struct ContactRows {
  int joint = 0;
  pinocchio::SE3 in_joint;  // robot surface frame in its parent joint frame
  Eigen::Matrix<double, 6, 6> joint_to_surface;  // twist transform
  bool placed = true;  // fixed or zero_force: a target pose
  pinocchio::SE3 target_inverse;
  // The environment surface: centre, axes (t, b, n as columns) and polygon.
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::MatrixX2d outward;  // (K, 2) half-plane normals in the surface frame
  Eigen::VectorXd offsets;   // (K,)
  Eigen::Matrix3Xd points;   // containment points of a free contact, surface frame
  int force_start = -1;      // -1: bears no force
  Matrix6X wrench_map;       // (6, 3N) forces [mg units] to the joint wrench [N, N m]
  Eigen::MatrixX3d face;     // friction faces (F, 3) in the contact frame, or empty
  // A rolling pad (a knee's, a forearm's), a point contact: its centre held (placed: at
  // the target's; free: on the plane), free to turn about it, its normal within acos(c)
  // of facing the surface: n.z <= -c.
  bool rolling = false;
  double tilt_cosine = 0.0;  // c; 0 for a rigid contact: n.z <= 0, facing
  double least_force = 0.0;  // [m g] the least summed normal force it takes (0: none)
};

// The feet-crossing row (mc_gym.planning.foot_separation): the left and right soles'
// joints and centres in their joint frames, the base joint (its y axis the lateral
// one) and the separation w.
struct FootSeparation {
  int joints[2] = {0, 0};
  Eigen::Vector3d centres[2];
  int base = 1;
  double separation = 0.0;
};

struct Evaluation {
  Eigen::VectorXd eq;
  RowMatrix eq_jac;
  Eigen::VectorXd ineq;
  RowMatrix ineq_jac;
  double cost = 0.0;
  Eigen::VectorXd cost_grad;
  RowMatrix cost_hess;
  double merit_violation = 0.0;
  Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> mirrored;
  Eigen::Matrix<bool, Eigen::Dynamic, 1> in_merit;  // all inequality rows but collisions
  // contact geometry, contact area, [collisions,] [static equilibrium, torque limits,]
  // friction, [foot separation,] joint limits: collisions at linearisation points, two
  // with statics, the feet's row where the problem has it (its row last).
  std::vector<std::pair<std::string, double>> violations;
};

struct ObjectiveTerms {
  Eigen::VectorXd q_guide;
  Eigen::VectorXd weights;  // W (nv)
  double gamma = 0.0;
  double beta = 0.0;
  int target_term = -1;  // the contact whose pose on its surface has a target
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  Eigen::MatrixXd base_hessian;
};

class StaticsProblem {
 public:
  StaticsProblem(const pinocchio::Model& model, pinocchio::Data& data,
                 std::vector<ContactRows> terms, int nf, bool statics, double weight,
                 Eigen::VectorXd tau_max, Eigen::VectorXd joint_lower,
                 Eigen::VectorXd joint_upper, double area_floor, ObjectiveTerms objective);

  // The rows of collision avoidance (constraint 5) join the evaluations with
  // Jacobians, after the contact geometry's; `pairs` must outlive the problem.
  void use_collisions(CollisionPairs& pairs) { collisions_ = &pairs; }

  // The feet-crossing row joins every evaluation, after the friction rows.
  void use_foot_separation(const FootSeparation& feet) {
    feet_ = feet;
    has_feet_ = true;
  }

  const pinocchio::Model& model() const { return model_; }
  int nf() const { return nf_; }
  const Eigen::VectorXd& joint_lower() const { return joint_lower_; }
  const Eigen::VectorXd& joint_upper() const { return joint_upper_; }

  Evaluation evaluate(const Eigen::Ref<const Eigen::VectorXd>& q,
                      const Eigen::Ref<const Eigen::VectorXd>& phi, bool with_jacobians);

  // (x, y, yaw) of a contact's surface frame on its environment surface, with the
  // Gauss-Newton rows of the β term (after kinematics and joint Jacobians).
  Eigen::Vector3d pose_on_surface(int term, Eigen::Matrix3Xd* jacobian);

 private:
  Eigen::Matrix<double, 6, Eigen::Dynamic> surface_jacobian(const ContactRows& term);
  void geometry(Evaluation& out, std::vector<Eigen::VectorXd>& ineq,
                std::vector<Eigen::MatrixXd>& ineq_jac, bool with_jacobians);
  void statics(Evaluation& out, std::vector<Eigen::VectorXd>& ineq,
               std::vector<Eigen::MatrixXd>& ineq_jac,
               const Eigen::Ref<const Eigen::VectorXd>& q,
               const Eigen::Ref<const Eigen::VectorXd>& phi, bool with_jacobians);
  void foot_separation(Evaluation& out, std::vector<Eigen::VectorXd>& ineq,
                       std::vector<Eigen::MatrixXd>& ineq_jac, bool with_jacobians);
  void objective(Evaluation& out, const Eigen::Ref<const Eigen::VectorXd>& q,
                 const Eigen::Ref<const Eigen::VectorXd>& phi, bool with_jacobians);

  const pinocchio::Model& model_;
  pinocchio::Data& data_;
  std::vector<ContactRows> terms_;
  int nv_, nf_;
  bool statics_;
  double weight_;
  Eigen::VectorXd tau_max_, joint_lower_, joint_upper_;
  double area_floor_;
  ObjectiveTerms objective_;
  CollisionPairs* collisions_ = nullptr;
  FootSeparation feet_;
  bool has_feet_ = false;
  std::vector<int> loaded_joints_;
  std::vector<pinocchio::Force> fext_;
  Eigen::MatrixXd torque_dq_;
  Eigen::Matrix<double, 6, Eigen::Dynamic> joint_jacobian_;
  std::vector<Eigen::VectorXd> eq_values_;
  std::vector<Eigen::MatrixXd> eq_rows_;
};

}  // namespace mc_gym
