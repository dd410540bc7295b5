// The narrow phase of the collision constraints and its three exact bounds before it
// (mc_gym.planning.collision_constraints documents them; chapter §3.2, constraint 5).
#pragma once

#include <memory>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>
#include <coal/collision_data.h>
#include <coal/distance.h>
#include <pinocchio/multibody.hpp>

#include "statics_problem.hpp"

namespace mc_gym {

// A robot's convex piece on its joint: placement in the joint frame, local box
// (centre, half extents), the box's half diagonal, and the velocity coordinates
// that move it (its joint's supporting joints).
struct Piece {
  const coal::CollisionGeometry* geometry = nullptr;
  int joint = 0;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_center = Eigen::Vector3d::Zero();
  Eigen::Vector3d box_half = Eigen::Vector3d::Zero();
  std::vector<int> support;  // velocity indices
};

// A scene body, fixed in the world: placement and oriented box.
struct SceneBody {
  const coal::CollisionGeometry* geometry = nullptr;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // of the placement and box
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  Eigen::Vector3d middle = Eigen::Vector3d::Zero();  // world box centre
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
};

// Pairs closer than a bound: table rows, signed distances, nearest points on the
// first and second body (K, 6), unit normals from the first to the second (K, 3).
struct Near {
  Eigen::VectorXi rows;
  Eigen::VectorXd distance;
  RowMatrix points;
  RowMatrix normal;
};

// A robot's pieces and a scene's bodies, and their placements at the last kinematics:
// one per robot and scene, shared by the sets of pairs in it.
class CollisionWorld {
 public:
  CollisionWorld(std::vector<Piece> pieces, std::vector<SceneBody> scene);
  int pieces() const { return static_cast<int>(pieces_.size()); }
  int bodies() const { return static_cast<int>(pieces_.size() + scene_.size()); }

 private:
  friend class CollisionPairs;
  void place(const pinocchio::Data& data);
  const Eigen::Matrix3d& rotation(int body) const;
  const Eigen::Vector3d& middle(int body) const;
  const Eigen::Vector3d& half(int body) const;

  std::vector<Piece> pieces_;
  std::vector<SceneBody> scene_;
  std::vector<double> reach_;  // half diagonals of the pieces' boxes
  // The pieces' world placements and box centres at the last kinematics; world boxes
  // of the pieces, then of the scene bodies.
  std::vector<Eigen::Matrix3d> rotation_;
  std::vector<Eigen::Vector3d> origin_, middle_, low_, high_;
};

// The pairs of one constraint set: the first body a robot piece, the second an index
// into [robot pieces; scene bodies], with their margins d_min and activations, and what
// each pair keeps between calls: coal's distance functor (its GJK guess) and the
// coherence state (its distance d_0 at its last narrow phase, -inf for none yet, and
// the first body's box centre and rotation in the second's frame then). Kept per set,
// not per robot and scene: a warm GJK guess changes distances at round-off, and a
// problem's outcome would then depend on the problems solved before it.
class CollisionPairs {
 public:
  CollisionPairs(std::shared_ptr<CollisionWorld> world, Eigen::VectorXi first,
                 Eigen::VectorXi second, Eigen::VectorXd margin, Eigen::VectorXd activation,
                 double gap_guard);
  CollisionPairs(const CollisionPairs&) = delete;  // it owns coal's functors
  CollisionPairs& operator=(const CollisionPairs&) = delete;

  // The pairs within their activation (after kinematics), with the coherence bound.
  Near witnesses(const pinocchio::Data& data);
  // coal's witnesses of the pairs `rows`, whatever their distance (after kinematics).
  Near pairs(const pinocchio::Data& data, const Eigen::VectorXi& rows);
  // The pairs whose world boxes, then oriented boxes, are within their activation.
  Eigen::VectorXi boxed(const pinocchio::Data& data);
  // d d / d q (K, nv) of the pairs, after joint Jacobians (data.J).
  RowMatrix jacobian(const pinocchio::Data& data, const Near& near) const;
  // g + G dq <= 0 for the pairs within their activation: g = d_min - d, G = -dd/dq
  // (G after joint Jacobians; empty without `with_jacobians`).
  std::pair<Eigen::VectorXd, RowMatrix> rows(const pinocchio::Data& data, bool with_jacobians);

  const Eigen::VectorXd& margin() const { return margin_; }  // d_min of each pair [m]
  void set_margin(const Eigen::VectorXd& margin);

 private:
  // coal's distances of the pairs `rows` (all of them) at the placements of place(),
  // and the witnesses of those closer than `within` (one bound per row; none: all).
  std::pair<Near, Eigen::VectorXd> narrow(const Eigen::VectorXi& rows,
                                          const Eigen::VectorXd* within);
  bool box_near(int row) const;
  double oriented_gap(int row) const;
  bool is_self(int row) const { return second_(row) < world_->pieces(); }

  std::shared_ptr<CollisionWorld> world_;
  Eigen::VectorXi first_, second_;
  Eigen::VectorXd margin_, activation_;
  double gap_guard_;
  std::vector<double> last_distance_;
  std::vector<Eigen::Vector3d> last_center_;
  std::vector<Eigen::Matrix3d> last_rotation_;
  std::unordered_map<int, std::unique_ptr<coal::ComputeDistance>> functors_;
  coal::DistanceRequest request_;
};

}  // namespace mc_gym
