// See collision_pairs.hpp and mc_gym/planning/collision_constraints.py.
#include "collision_pairs.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

namespace mc_gym {

CollisionWorld::CollisionWorld(std::vector<Piece> pieces, std::vector<SceneBody> scene)
    : pieces_(std::move(pieces)),
      scene_(std::move(scene)),
      rotation_(pieces_.size()),
      origin_(pieces_.size()),
      middle_(pieces_.size()),
      low_(pieces_.size() + scene_.size()),
      high_(pieces_.size() + scene_.size()) {
  for (const auto& piece : pieces_) reach_.push_back(piece.box_half.norm());
  for (std::size_t i = 0; i < scene_.size(); ++i) {  // fixed: their world boxes once
    const SceneBody& body = scene_[i];
    const Eigen::Vector3d reach = body.rotation.cwiseAbs() * body.half;
    low_[pieces_.size() + i] = body.middle - reach;
    high_[pieces_.size() + i] = body.middle + reach;
  }
}

const Eigen::Matrix3d& CollisionWorld::rotation(int body) const {
  return body < pieces() ? rotation_[body] : scene_[body - pieces()].rotation;
}

const Eigen::Vector3d& CollisionWorld::middle(int body) const {
  return body < pieces() ? middle_[body] : scene_[body - pieces()].middle;
}

const Eigen::Vector3d& CollisionWorld::half(int body) const {
  return body < pieces() ? pieces_[body].box_half : scene_[body - pieces()].half;
}

void CollisionWorld::place(const pinocchio::Data& data) {
  for (std::size_t i = 0; i < pieces_.size(); ++i) {
    const Piece& piece = pieces_[i];
    const pinocchio::SE3& joint = data.oMi[piece.joint];
    rotation_[i] = joint.rotation() * piece.rotation;
    origin_[i] = joint.rotation() * piece.origin + joint.translation();
    middle_[i] = rotation_[i] * piece.box_center + origin_[i];
    // World boxes m ± |R| h, exactly the bounds of the rotated corners.
    const Eigen::Vector3d reach = rotation_[i].cwiseAbs() * piece.box_half;
    low_[i] = middle_[i] - reach;
    high_[i] = middle_[i] + reach;
  }
}

CollisionPairs::CollisionPairs(std::shared_ptr<CollisionWorld> world, Eigen::VectorXi first,
                               Eigen::VectorXi second, Eigen::VectorXd margin,
                               Eigen::VectorXd activation, double gap_guard)
    : world_(std::move(world)),
      first_(std::move(first)),
      second_(std::move(second)),
      margin_(std::move(margin)),
      activation_(std::move(activation)),
      gap_guard_(gap_guard),
      last_distance_(first_.size(), -std::numeric_limits<double>::infinity()),
      last_center_(first_.size(), Eigen::Vector3d::Zero()),
      last_rotation_(first_.size(), Eigen::Matrix3d::Zero()) {
  request_.enable_signed_distance = true;
  const Eigen::Index count = first_.size();
  if (second_.size() != count || activation_.size() != count)
    throw std::invalid_argument("first, second and activation: one entry per pair");
  for (Eigen::Index row = 0; row < count; ++row)
    if (first_(row) < 0 || first_(row) >= world_->pieces() || second_(row) < 0 ||
        second_(row) >= world_->bodies())
      throw std::invalid_argument("pair " + std::to_string(row) + " names no body");
  set_margin(margin_);
}

void CollisionPairs::set_margin(const Eigen::VectorXd& margin) {
  if (margin.size() != first_.size())
    throw std::invalid_argument("one margin per pair: " + std::to_string(first_.size()) +
                                ", got " + std::to_string(margin.size()));
  margin_ = margin;
}

std::pair<Eigen::VectorXd, RowMatrix> CollisionPairs::rows(const pinocchio::Data& data,
                                                          bool with_jacobians) {
  const Near near = witnesses(data);
  Eigen::VectorXd g(near.rows.size());
  for (Eigen::Index k = 0; k < g.size(); ++k) g(k) = margin_(near.rows(k)) - near.distance(k);
  if (!with_jacobians) return {std::move(g), RowMatrix(0, data.J.cols())};
  return {std::move(g), -jacobian(data, near)};
}

bool CollisionPairs::box_near(int row) const {
  const int a = first_(row), b = second_(row);
  const auto& low = world_->low_;
  const auto& high = world_->high_;
  const Eigen::Vector3d gap = (low[b] - high[a]).cwiseMax(low[a] - high[b]).cwiseMax(0.0);
  return gap.squaredNorm() <= activation_(row) * activation_(row);
}

// On each face axis u of either box, the gap between the projections
// u.m ± |u^T R| h bounds the distance from below.
double CollisionPairs::oriented_gap(int row) const {
  const CollisionWorld& w = *world_;
  const int a = first_(row), b = second_(row);
  const Eigen::Matrix3d& Ra = w.rotation(a);
  const Eigen::Matrix3d relative = Ra.transpose() * w.rotation(b);
  const Eigen::Vector3d offset_a = Ra.transpose() * (w.middle(b) - w.middle(a));
  const Eigen::Vector3d offset_b = relative.transpose() * offset_a;
  const Eigen::Matrix3d absolute = relative.cwiseAbs();
  const Eigen::Vector3d gap_a = offset_a.cwiseAbs() - w.half(a) - absolute * w.half(b);
  const Eigen::Vector3d gap_b =
      offset_b.cwiseAbs() - w.half(b) - absolute.transpose() * w.half(a);
  return std::max(gap_a.maxCoeff(), gap_b.maxCoeff());
}

Near CollisionPairs::witnesses(const pinocchio::Data& data) {
  CollisionWorld& w = *world_;
  w.place(data);
  std::vector<int> candidates;
  for (Eigen::Index index = 0; index < first_.size(); ++index) {
    const int row = static_cast<int>(index);
    if (!box_near(row)) continue;
    // Coherence: d >= d_0 - (|Δc_r| + |ΔR_r|_F |h|), the first body's box centre and
    // rotation in the second body's frame.
    const int a = first_(row), b = second_(row);
    const Eigen::Matrix3d to_second = w.rotation(b).transpose();
    const Eigen::Vector3d center = to_second * (w.middle(a) - w.middle(b));
    const Eigen::Matrix3d relative = to_second * w.rotation(a);
    const double moved = (center - last_center_[row]).norm() +
                         (relative - last_rotation_[row]).norm() * w.reach_[a];
    if (last_distance_[row] - moved >= activation_(row)) continue;
    last_center_[row] = center;
    last_rotation_[row] = relative;
    // Oriented boxes: their gap is the next coherence bound's distance of a pair they drop.
    const double gap = oriented_gap(row);
    if (gap > activation_(row) + (is_self(row) ? 0.0 : gap_guard_)) {
      last_distance_[row] = gap;
      continue;
    }
    candidates.push_back(row);
  }
  const Eigen::VectorXi rows = Eigen::Map<Eigen::VectorXi>(candidates.data(), candidates.size());
  Eigen::VectorXd within(rows.size());
  for (Eigen::Index i = 0; i < rows.size(); ++i) within(i) = activation_(rows(i));
  auto [near, distances] = narrow(rows, &within);
  for (Eigen::Index i = 0; i < rows.size(); ++i) last_distance_[rows(i)] = distances(i);
  return near;
}

Near CollisionPairs::pairs(const pinocchio::Data& data, const Eigen::VectorXi& rows) {
  world_->place(data);
  return narrow(rows, nullptr).first;
}

std::pair<Near, Eigen::VectorXd> CollisionPairs::narrow(const Eigen::VectorXi& rows,
                                                        const Eigen::VectorXd* within) {
  CollisionWorld& w = *world_;
  const int count = w.pieces();
  auto transform = [&](int body) {
    if (body < count) return coal::Transform3s(w.rotation_[body], w.origin_[body]);
    const SceneBody& scene = w.scene_[body - count];
    return coal::Transform3s(scene.rotation, scene.translation);
  };
  Eigen::VectorXd distances(rows.size());
  std::vector<int> kept;
  std::vector<Eigen::Matrix<double, 1, 6>> points;
  std::vector<Eigen::RowVector3d> normals;
  for (Eigen::Index i = 0; i < rows.size(); ++i) {
    const int row = rows(i), a = first_(row), b = second_(row);
    auto& functor = functors_[row];
    if (!functor) {  // one per pair: it keeps GJK's guess between calls
      const coal::CollisionGeometry* other =
          b < count ? w.pieces_[b].geometry : w.scene_[b - count].geometry;
      functor = std::make_unique<coal::ComputeDistance>(w.pieces_[a].geometry, other);
    }
    coal::DistanceResult result;
    distances(i) = (*functor)(transform(a), transform(b), request_, result);
    if (within == nullptr || distances(i) < (*within)(i)) {
      kept.push_back(static_cast<int>(i));
      Eigen::Matrix<double, 1, 6> ends;
      ends << result.nearest_points[0].transpose(), result.nearest_points[1].transpose();
      points.push_back(ends);
      normals.push_back(result.normal.transpose());
    }
  }
  Near near;
  const Eigen::Index size = static_cast<Eigen::Index>(kept.size());
  near.rows.resize(size);
  near.distance.resize(size);
  near.points.resize(size, 6);
  near.normal.resize(size, 3);
  for (Eigen::Index k = 0; k < size; ++k) {
    near.rows(k) = rows(kept[k]);
    near.distance(k) = distances(kept[k]);
    near.points.row(k) = points[k];
    near.normal.row(k) = normals[k];
  }
  return {std::move(near), std::move(distances)};
}

Eigen::VectorXi CollisionPairs::boxed(const pinocchio::Data& data) {
  world_->place(data);
  std::vector<int> rows;
  for (Eigen::Index index = 0; index < first_.size(); ++index) {
    const int row = static_cast<int>(index);
    if (box_near(row) && oriented_gap(row) <= activation_(row) + (is_self(row) ? 0.0 : gap_guard_))
      rows.push_back(row);
  }
  return Eigen::Map<Eigen::VectorXi>(rows.data(), rows.size());
}

// A witness point p on a piece, normal n away from its body: its row of
// n^T (J_p2 - J_p1) is [n; p x n]^T data.J over the piece's supporting joints
// (data.J: every joint's motion as a spatial velocity at the world origin).
RowMatrix CollisionPairs::jacobian(const pinocchio::Data& data, const Near& near) const {
  const Eigen::Index nv = data.J.cols();
  RowMatrix rows = RowMatrix::Zero(near.rows.size(), nv);
  auto add_end = [&](Eigen::Index k, int piece, const Eigen::Vector3d& point,
                     const Eigen::Vector3d& normal) {
    Eigen::Matrix<double, 6, 1> w;
    w << normal, point.cross(normal);
    for (int column : world_->pieces_[piece].support)
      rows(k, column) += w.dot(data.J.col(column));
  };
  for (Eigen::Index k = 0; k < near.rows.size(); ++k) {
    const int row = near.rows(k);
    const Eigen::Vector3d normal = near.normal.row(k).transpose();
    add_end(k, first_(row), near.points.row(k).head<3>().transpose(), -normal);
    if (is_self(row))
      add_end(k, second_(row), near.points.row(k).tail<3>().transpose(), normal);
  }
  return rows;
}

}  // namespace mc_gym
