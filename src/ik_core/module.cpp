// Python bindings of the compiled IK-and-statics core (mc_gym._ik_core).
//
// pinocchio's Model and Data arrive as the boost.python objects of the `pin` package
// and are used in place: the compiled code and Python share one Data.
#include <nanobind/eigen/dense.h>
#include <nanobind/nanobind.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/shared_ptr.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>

#include <boost/python.hpp>
#include <pinocchio/config.hpp>

#include "collision_pairs.hpp"
#include "daqp_step.hpp"
#include "sqp.hpp"
#include "statics_problem.hpp"

namespace nb = nanobind;
namespace bp = boost::python;

namespace {

template <class T>
T& borrow(nb::handle object, const char* expected) {
  bp::object wrapped{bp::handle<>(bp::borrowed(object.ptr()))};
  bp::extract<T&> extracted(wrapped);
  if (!extracted.check())
    throw nb::type_error((std::string("expected ") + expected + ", got " +
                          nb::cast<std::string>(nb::str(object.type())))
                             .c_str());
  return extracted();
}

pinocchio::SE3 se3(const Eigen::Matrix4d& homogeneous) {
  return pinocchio::SE3(homogeneous.topLeftCorner<3, 3>(), homogeneous.topRightCorner<3, 1>());
}

nb::tuple to_python(mc_gym::Evaluation&& e) {
  nb::dict violations;
  for (const auto& [name, value] : e.violations) violations[name.c_str()] = value;
  return nb::make_tuple(std::move(e.eq), std::move(e.eq_jac), std::move(e.ineq),
                        std::move(e.ineq_jac), e.cost, std::move(e.cost_grad),
                        std::move(e.cost_hess), violations, e.merit_violation,
                        std::move(e.mirrored), std::move(e.in_merit));
}

nb::tuple to_python(mc_gym::Near&& near) {
  return nb::make_tuple(std::move(near.rows), std::move(near.distance), std::move(near.points),
                        std::move(near.normal));
}

nb::tuple to_python(const mc_gym::QpStep& step) {
  return nb::make_tuple(step.found ? nb::cast(step.step) : nb::none(),
                        step.has_multipliers ? nb::cast(step.multipliers) : nb::none());
}

// A Python QP step, fn(evaluation, gradient, lower, upper, elastic) -> (step or None,
// multipliers or None), as the SQP's fallback.
mc_gym::QpFunction python_steps(nb::object fn) {
  if (fn.is_none()) return {};
  return [fn](const mc_gym::Evaluation& e, const Eigen::VectorXd& gradient,
              const Eigen::VectorXd& lower, const Eigen::VectorXd& upper, bool elastic) {
    auto answer = nb::cast<nb::tuple>(fn(to_python(mc_gym::Evaluation(e)), gradient, lower,
                                         upper, elastic));
    mc_gym::QpStep step;
    if (!answer[0].is_none()) {
      step.found = true;
      step.step = nb::cast<Eigen::VectorXd>(answer[0]);
    }
    if (!answer[1].is_none()) {
      step.has_multipliers = true;
      step.multipliers = nb::cast<Eigen::VectorXd>(answer[1]);
    }
    return step;
  };
}

const coal::CollisionGeometry* geometry(nb::handle object) {
  return &borrow<coal::CollisionGeometry>(object, "coal.CollisionGeometry");
}

}  // namespace

NB_MODULE(_ik_core, m) {
  m.doc() = "The IK-and-statics problem's evaluation in C++ (mc_gym.planning.ik_statics_problem).";
  m.attr("pinocchio_version") = PINOCCHIO_VERSION;

  nb::class_<mc_gym::ContactRows>(m, "ContactRows")
      .def(
          "__init__",
          [](mc_gym::ContactRows* self, int joint, const Eigen::Matrix4d& in_joint,
             const Eigen::Matrix<double, 6, 6>& joint_to_surface, bool placed,
             const Eigen::Matrix4d& target_inverse, const Eigen::Vector3d& center,
             const Eigen::Matrix3d& axes, const Eigen::MatrixX2d& outward,
             const Eigen::VectorXd& offsets, const Eigen::Matrix3Xd& points, int force_start,
             const mc_gym::Matrix6X& wrench_map, const Eigen::MatrixX3d& face, bool rolling,
             double tilt_cosine, double least_force) {
            new (self) mc_gym::ContactRows{joint,   se3(in_joint), joint_to_surface,
                                           placed,  se3(target_inverse), center,
                                           axes,    outward,       offsets,
                                           points,  force_start,   wrench_map,
                                           face,    rolling,       tilt_cosine,
                                           least_force};
          },
          nb::arg("joint"), nb::arg("in_joint"), nb::arg("joint_to_surface"), nb::arg("placed"),
          nb::arg("target_inverse"), nb::arg("center"), nb::arg("axes"), nb::arg("outward"),
          nb::arg("offsets"), nb::arg("points"), nb::arg("force_start"), nb::arg("wrench_map"),
          nb::arg("face"), nb::arg("rolling") = false, nb::arg("tilt_cosine") = 0.0,
          nb::arg("least_force") = 0.0);

  nb::class_<mc_gym::CollisionWorld>(m, "CollisionWorld")
      .def(
          "__init__",
          [](mc_gym::CollisionWorld* self, nb::list robot_geometries,
             const Eigen::VectorXi& joints, const mc_gym::RowMatrix& rotations,
             const mc_gym::RowMatrix& origins, const mc_gym::RowMatrix& box_centers,
             const mc_gym::RowMatrix& box_halves, std::vector<std::vector<int>> supports,
             nb::list scene_geometries, const mc_gym::RowMatrix& scene_rotations,
             const mc_gym::RowMatrix& scene_translations, const mc_gym::RowMatrix& scene_middles,
             const mc_gym::RowMatrix& scene_halves) {
            std::vector<mc_gym::Piece> pieces(nb::len(robot_geometries));
            for (std::size_t i = 0; i < pieces.size(); ++i) {
              auto& piece = pieces[i];
              piece.geometry = geometry(robot_geometries[i]);
              piece.joint = joints(i);
              piece.rotation = rotations.middleRows<3>(3 * i);
              piece.origin = origins.row(i).transpose();
              piece.box_center = box_centers.row(i).transpose();
              piece.box_half = box_halves.row(i).transpose();
              piece.support = std::move(supports.at(i));
            }
            std::vector<mc_gym::SceneBody> scene(nb::len(scene_geometries));
            for (std::size_t i = 0; i < scene.size(); ++i) {
              auto& body = scene[i];
              body.geometry = geometry(scene_geometries[i]);
              body.rotation = scene_rotations.middleRows<3>(3 * i);
              body.translation = scene_translations.row(i).transpose();
              body.middle = scene_middles.row(i).transpose();
              body.half = scene_halves.row(i).transpose();
            }
            new (self) mc_gym::CollisionWorld(std::move(pieces), std::move(scene));
          },
          nb::arg("robot_geometries"), nb::arg("joints"), nb::arg("rotations"),
          nb::arg("origins"), nb::arg("box_centers"), nb::arg("box_halves"),
          nb::arg("supports"), nb::arg("scene_geometries"), nb::arg("scene_rotations"),
          nb::arg("scene_translations"), nb::arg("scene_middles"), nb::arg("scene_halves"),
          nb::keep_alive<1, 2>(),
          nb::keep_alive<1, 9>());

  nb::class_<mc_gym::CollisionPairs>(m, "CollisionPairs")
      .def(nb::init<std::shared_ptr<mc_gym::CollisionWorld>, Eigen::VectorXi, Eigen::VectorXi,
                    Eigen::VectorXd, Eigen::VectorXd, double>(),
           nb::arg("world"), nb::arg("first"), nb::arg("second"), nb::arg("margin"),
           nb::arg("activation"), nb::arg("gap_guard"))
      .def_prop_rw(
          "margin", [](const mc_gym::CollisionPairs& self) { return self.margin(); },
          [](mc_gym::CollisionPairs& self, const Eigen::VectorXd& margin) {
            self.set_margin(margin);
          })
      .def(
          "rows",
          [](mc_gym::CollisionPairs& self, nb::handle data, bool with_jacobians) {
            auto [g, G] = self.rows(borrow<pinocchio::Data>(data, "pinocchio.Data"),
                                    with_jacobians);
            return nb::make_tuple(std::move(g), std::move(G));
          },
          nb::arg("data"), nb::arg("with_jacobians"))
      .def(
          "witnesses",
          [](mc_gym::CollisionPairs& self, nb::handle data) {
            return to_python(self.witnesses(borrow<pinocchio::Data>(data, "pinocchio.Data")));
          },
          nb::arg("data"))
      .def(
          "pairs",
          [](mc_gym::CollisionPairs& self, nb::handle data, const Eigen::VectorXi& rows) {
            return to_python(self.pairs(borrow<pinocchio::Data>(data, "pinocchio.Data"), rows));
          },
          nb::arg("data"), nb::arg("rows"))
      .def(
          "boxed",
          [](mc_gym::CollisionPairs& self, nb::handle data) {
            return self.boxed(borrow<pinocchio::Data>(data, "pinocchio.Data"));
          },
          nb::arg("data"))
      .def(
          "jacobian",
          [](const mc_gym::CollisionPairs& self, nb::handle data, Eigen::VectorXi rows,
             mc_gym::RowMatrix points, mc_gym::RowMatrix normal) {
            mc_gym::Near near{std::move(rows), Eigen::VectorXd(), std::move(points),
                              std::move(normal)};
            return self.jacobian(borrow<pinocchio::Data>(data, "pinocchio.Data"), near);
          },
          nb::arg("data"), nb::arg("rows"), nb::arg("points"), nb::arg("normal"));

  nb::class_<mc_gym::StaticsProblem>(m, "StaticsProblem")
      .def(
          "__init__",
          [](mc_gym::StaticsProblem* self, nb::handle model, nb::handle data,
             std::vector<mc_gym::ContactRows> terms, int nf, bool statics, double weight,
             Eigen::VectorXd tau_max, Eigen::VectorXd joint_lower, Eigen::VectorXd joint_upper,
             double area_floor, Eigen::VectorXd q_guide, Eigen::VectorXd weights, double gamma,
             double beta, int target_term, const Eigen::Vector3d& target,
             Eigen::MatrixXd base_hessian) {
            auto& pin_model = borrow<pinocchio::Model>(model, "pinocchio.Model");
            auto& pin_data = borrow<pinocchio::Data>(data, "pinocchio.Data");
            mc_gym::ObjectiveTerms objective{std::move(q_guide), std::move(weights), gamma,
                                             beta, target_term, target,
                                             std::move(base_hessian)};
            new (self) mc_gym::StaticsProblem(pin_model, pin_data, std::move(terms), nf, statics,
                                              weight, std::move(tau_max),
                                              std::move(joint_lower), std::move(joint_upper),
                                              area_floor, std::move(objective));
          },
          nb::arg("model"), nb::arg("data"), nb::arg("terms"), nb::arg("nf"), nb::arg("statics"),
          nb::arg("weight"), nb::arg("tau_max"), nb::arg("joint_lower"), nb::arg("joint_upper"),
          nb::arg("area_floor"), nb::arg("q_guide"), nb::arg("weights"), nb::arg("gamma"),
          nb::arg("beta"), nb::arg("target_term"), nb::arg("target"), nb::arg("base_hessian"),
          nb::keep_alive<1, 2>(), nb::keep_alive<1, 3>())
      .def("use_collisions", &mc_gym::StaticsProblem::use_collisions, nb::arg("pairs"),
           nb::keep_alive<1, 2>())
      .def(
          "use_foot_separation",
          [](mc_gym::StaticsProblem& self, int left_joint, const Eigen::Vector3d& left_centre,
             int right_joint, const Eigen::Vector3d& right_centre, int base, double separation) {
            mc_gym::FootSeparation feet;
            feet.joints[0] = left_joint;
            feet.joints[1] = right_joint;
            feet.centres[0] = left_centre;
            feet.centres[1] = right_centre;
            feet.base = base;
            feet.separation = separation;
            self.use_foot_separation(feet);
          },
          nb::arg("left_joint"), nb::arg("left_centre"), nb::arg("right_joint"),
          nb::arg("right_centre"), nb::arg("base"), nb::arg("separation"))
      .def(
          "evaluate",
          [](mc_gym::StaticsProblem& self, const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& phi, bool with_jacobians) {
            return to_python(self.evaluate(q, phi, with_jacobians));
          },
          nb::arg("q"), nb::arg("phi"), nb::arg("with_jacobians"))
      .def(
          "pose_on_surface",
          [](mc_gym::StaticsProblem& self, int term, bool with_jacobian) {
            Eigen::Matrix3Xd jacobian;
            Eigen::Vector3d pose = self.pose_on_surface(term, with_jacobian ? &jacobian : nullptr);
            return nb::make_tuple(pose, with_jacobian ? nb::cast(jacobian) : nb::none());
          },
          nb::arg("term"), nb::arg("with_jacobian"));

  nb::class_<mc_gym::DaqpSteps>(m, "DaqpSteps")
      .def(nb::init<>())
      .def(
          "solve",
          [](mc_gym::DaqpSteps& self, Eigen::VectorXd eq, mc_gym::RowMatrix eq_jac,
             Eigen::VectorXd ineq, mc_gym::RowMatrix ineq_jac, const Eigen::VectorXd& gradient,
             mc_gym::RowMatrix hessian, const Eigen::VectorXd& lower,
             const Eigen::VectorXd& upper,
             Eigen::Matrix<int, Eigen::Dynamic, 2, Eigen::RowMajor> mirrored) {
            mc_gym::Evaluation e;
            e.mirrored = std::move(mirrored);
            e.eq = std::move(eq);
            e.eq_jac = std::move(eq_jac);
            e.ineq = std::move(ineq);
            e.ineq_jac = std::move(ineq_jac);
            e.cost_hess = std::move(hessian);
            return to_python(self.solve(e, gradient, lower, upper));
          },
          nb::arg("eq"), nb::arg("eq_jac"), nb::arg("ineq"), nb::arg("ineq_jac"),
          nb::arg("gradient"), nb::arg("hessian"), nb::arg("lower"), nb::arg("upper"),
          nb::arg("mirrored"))
      .def_prop_ro("dual", &mc_gym::DaqpSteps::dual);

  nb::class_<mc_gym::Sqp>(m, "Sqp")
      .def(
          "__init__",
          [](mc_gym::Sqp* self, mc_gym::StaticsProblem& problem, int max_iterations,
             double trust_radius, double step_tol, double cost_tol, int stall_iterations,
             double stall_ratio, std::vector<std::pair<std::string, double>> tolerances,
             bool compiled_qp, nb::object fallback) {
            mc_gym::SqpSettings settings{max_iterations, trust_radius,     step_tol,
                                         cost_tol,       stall_iterations, stall_ratio,
                                         std::move(tolerances), compiled_qp};
            new (self) mc_gym::Sqp(problem, std::move(settings), python_steps(fallback));
          },
          nb::arg("problem"), nb::arg("max_iterations"), nb::arg("trust_radius"),
          nb::arg("step_tol"), nb::arg("cost_tol"), nb::arg("stall_iterations"),
          nb::arg("stall_ratio"), nb::arg("tolerances"), nb::arg("compiled_qp"),
          nb::arg("fallback").none(), nb::keep_alive<1, 2>())
      .def(
          "solve",
          [](mc_gym::Sqp& self, Eigen::VectorXd q, Eigen::VectorXd phi) {
            mc_gym::SqpOutcome out = self.solve(std::move(q), std::move(phi));
            nb::dict violations;
            for (const auto& [name, value] : out.evaluation.violations)
              violations[name.c_str()] = value;
            return nb::make_tuple(std::move(out.q), std::move(out.phi), out.iterations,
                                  out.success, out.reason, out.evaluation.cost, violations);
          },
          nb::arg("q"), nb::arg("phi"))
      .def("step_bounds", &mc_gym::Sqp::step_bounds, nb::arg("q"), nb::arg("radius"));
}
