// Kinematics: MDH rows, the kinematic model, forward kinematics, frame Jacobians and inverse
// kinematics, numpy arrays in and out (kinematics.hpp).
#include "bindings.hpp"

#include "manikin/kinematics.hpp"

#include <pybind11/numpy.h>

#include <stdexcept>

namespace manikin::py_bindings {

namespace {

// A frame given as an index (-1: the end effector) or by name.
int resolve_frame(const KinematicModel& model, const py::object& frame) {
  int f = -1;
  if (py::isinstance<py::str>(frame)) {
    const std::string name = frame.cast<std::string>();
    f = model.frame_index(name);
    if (f < 0) throw std::invalid_argument("the model has no frame named '" + name + "'");
    return f;
  }
  f = frame.cast<int>();
  f = model.frame_or_end_effector(f);
  if (f < 0 || f >= model.num_frames())
    throw std::out_of_range("frame " + std::to_string(f) + " is not in [0, " + std::to_string(model.num_frames()) + ")");
  return f;
}

const char* joint_type_name(JointType t) {
  switch (t) {
    case JointType::revolute: return "revolute";
    case JointType::prismatic: return "prismatic";
    case JointType::fixed: return "fixed";
  }
  return "fixed";
}

JointType joint_type_from(const std::string& s) {
  if (s == "revolute") return JointType::revolute;
  if (s == "prismatic") return JointType::prismatic;
  if (s == "fixed") return JointType::fixed;
  throw std::invalid_argument("joint type must be 'revolute', 'prismatic' or 'fixed', got '" + s + "'");
}

Pose pose_from(const Eigen::Matrix4d& T) {
  Pose p = Pose::Identity();
  const Mat3 R = T.topLeftCorner<3, 3>();
  if (!(R.transpose() * R).isApprox(Mat3::Identity(), 1e-9) || R.determinant() < 0)
    throw std::invalid_argument("base: the 4x4 matrix's rotation part is not a rotation");
  p.linear() = R;
  p.translation() = T.topRightCorner<3, 1>();
  return p;
}

}  // namespace

void bind_kinematics(py::module_& m) {
  py::class_<MdhJoint>(m, "MdhJoint",
                       "One row of a modified Denavit-Hartenberg table (Khalil-Kleinfinger): frame j "
                       "placed from its antecedent by Rot(x, alpha) Trans(x, d) Rot(z, theta) Trans(z, r); "
                       "a revolute joint adds q to theta, a prismatic one to r. Angles in rad, lengths in m; "
                       "antecedent -1 is the base.")
      .def(py::init([](std::string name, int antecedent, const std::string& type, double alpha, double d, double theta,
                       double r, double lower, double upper) {
             MdhJoint j;
             j.name = std::move(name);
             j.antecedent = antecedent;
             j.type = joint_type_from(type);
             j.alpha = alpha;
             j.d = d;
             j.theta = theta;
             j.r = r;
             j.lower = lower;
             j.upper = upper;
             return j;
           }),
           py::arg("name"), py::arg("antecedent") = -1, py::arg("type") = "revolute", py::arg("alpha") = 0.0,
           py::arg("d") = 0.0, py::arg("theta") = 0.0, py::arg("r") = 0.0, py::arg("lower") = -pi,
           py::arg("upper") = pi, "A row: name, antecedent frame (-1: base), type 'revolute' | 'prismatic' | 'fixed', "
                                  "alpha, d, theta, r, and the joint limits on q.")
      .def_readwrite("name", &MdhJoint::name, "The frame's (and joint's) name.")
      .def_readwrite("antecedent", &MdhJoint::antecedent, "The frame it hangs from (-1: the base).")
      .def_property(
          "type", [](const MdhJoint& j) { return std::string(joint_type_name(j.type)); },
          [](MdhJoint& j, const std::string& s) { j.type = joint_type_from(s); },
          "'revolute', 'prismatic' or 'fixed'.")
      .def_readwrite("alpha", &MdhJoint::alpha, "Rotation about the antecedent's x (rad).")
      .def_readwrite("d", &MdhJoint::d, "Translation along the antecedent's x (m).")
      .def_readwrite("theta", &MdhJoint::theta, "Rotation about z (rad): the offset of a revolute joint.")
      .def_readwrite("r", &MdhJoint::r, "Translation along z (m): the offset of a prismatic joint.")
      .def_readwrite("lower", &MdhJoint::lower, "Lower limit on q (rad or m).")
      .def_readwrite("upper", &MdhJoint::upper, "Upper limit on q (rad or m).")
      .def("__repr__", [](const MdhJoint& j) {
        return "MdhJoint('" + j.name + "', antecedent=" + std::to_string(j.antecedent) + ", type='" +
               joint_type_name(j.type) + "')";
      });

  py::class_<KinematicModel>(m, "KinematicModel",
                             "An immutable MDH tree of frames: frames in order (antecedents first), the "
                             "degrees of freedom (DOF) of its moving joints, their limits and the end effector.")
      .def(py::init([](std::vector<MdhJoint> joints, std::optional<Eigen::Matrix4d> base, int end_effector) {
             return KinematicModel(std::move(joints), base ? pose_from(*base) : Pose::Identity(), end_effector);
           }),
           py::arg("joints"), py::arg("base") = py::none(), py::arg("end_effector") = -1,
           "A model from MDH rows, the base's pose (4x4, default identity) and the end-effector frame "
           "(-1: the last). ValueError names the row at fault.")
      .def_property_readonly("num_frames", &KinematicModel::num_frames, "Number of frames.")
      .def_property_readonly("num_dof", &KinematicModel::num_dof, "Number of degrees of freedom (moving joints).")
      .def_property_readonly("end_effector", [](const KinematicModel& k) { return k.frame_or_end_effector(-1); },
                             "The end-effector frame's index.")
      .def_property_readonly("joints", &KinematicModel::joints, "The MDH rows (copies), one per frame.")
      .def_property_readonly("base", [](const KinematicModel& k) { return Eigen::Matrix4d(k.base().matrix()); },
                             "The base's pose (4x4).")
      .def("dof_names", &KinematicModel::dof_names, "Every DOF's joint name, in DOF order.")
      .def("frame_names",
           [](const KinematicModel& k) {
             std::vector<std::string> out;
             for (const MdhJoint& j : k.joints()) out.push_back(j.name);
             return out;
           },
           "Every frame's name, in frame order.")
      .def("dof_index", &KinematicModel::dof_index, py::arg("name"),
           "The DOF (0-based) of the joint called `name`; -1 when there is none (no such frame, or a fixed one).")
      .def("frame_index", &KinematicModel::frame_index, py::arg("name"),
           "The index of the frame called `name`; -1 when absent.")
      .def("dof_of_frame", &KinematicModel::dof_of_frame, py::arg("frame"), "The DOF of a frame (-1: fixed).")
      .def("frame_of_dof", &KinematicModel::frame_of_dof, py::arg("dof"), "The frame of a DOF.")
      .def_property_readonly("lower_limits", &KinematicModel::lower_limits, "Lower joint limits (num_dof array).")
      .def_property_readonly("upper_limits", &KinematicModel::upper_limits, "Upper joint limits (num_dof array).")
      .def(
          "within_limits",
          [](const KinematicModel& k, const VecX& q) {
            check_size(q, k.num_dof(), "q");
            return k.within_limits(q);
          },
          py::arg("q"), "Whether every joint value of q lies within its limits.")
      .def("__repr__", [](const KinematicModel& k) {
        return "<KinematicModel: " + std::to_string(k.num_frames()) + " frames, " + std::to_string(k.num_dof()) +
               " DOF>";
      });

  m.def(
      "forward_kinematics",
      [](const KinematicModel& model, const VecX& q) {
        check_size(q, model.num_dof(), "q");
        KinematicData data(model);
        forward_kinematics(model, data, q);
        py::array_t<double> out({static_cast<py::ssize_t>(model.num_frames()), py::ssize_t{4}, py::ssize_t{4}});
        auto a = out.mutable_unchecked<3>();
        for (int f = 0; f < model.num_frames(); ++f) {
          const Eigen::Matrix4d T = homogeneous(data.frames[static_cast<size_t>(f)]);
          for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) a(f, r, c) = T(r, c);
        }
        return out;
      },
      py::arg("model"), py::arg("q"),
      "The world pose of every frame at posture q: an array (num_frames, 4, 4) of homogeneous "
      "matrices (rotation T[:3, :3], position T[:3, 3], m).");

  m.def(
      "frame_jacobian",
      [](const KinematicModel& model, const VecX& q, const py::object& frame, std::optional<Vec3> point) {
        check_size(q, model.num_dof(), "q");
        const int f = resolve_frame(model, frame);
        KinematicData data(model);
        forward_kinematics(model, data, q);
        MatX J = MatX::Zero(6, model.num_dof());
        frame_jacobian(model, data, f, J, point ? *point : Vec3::Zero());
        return J;
      },
      py::arg("model"), py::arg("q"), py::arg("frame") = -1, py::arg("point") = py::none(),
      "The geometric Jacobian (6 x num_dof: linear velocity rows 0-2, angular 3-5, world axes) of "
      "the point `point` (m, in the frame; default its origin) fixed in `frame` (an index, -1 for "
      "the end effector, or a name) at posture q.");

  py::class_<IkResult>(m, "IkResult", "What solve_ik found.")
      .def_readonly("q", &IkResult::q, "The posture.")
      .def_readonly("converged", &IkResult::converged, "Whether it is within tolerance.")
      .def_readonly("error", &IkResult::error, "Position error at the end (m).")
      .def_readonly("iterations", &IkResult::iterations, "Iterations used.")
      .def("__repr__", [](const IkResult& r) {
        return std::string("<IkResult converged=") + (r.converged ? "True" : "False") +
               " error=" + std::to_string(r.error) + ">";
      });

  m.def(
      "solve_ik",
      [](const KinematicModel& model, const Vec3& target, const VecX& seed, const py::object& frame,
         std::optional<Mat3> rotation, std::optional<std::vector<int>> active_dofs, double tolerance,
         int max_iterations, double damping, double orientation_weight) {
        check_size(seed, model.num_dof(), "seed");
        const int f = resolve_frame(model, frame);
        if (active_dofs)
          for (int d : *active_dofs)
            if (d < 0 || d >= model.num_dof())
              throw std::out_of_range("active DOF " + std::to_string(d) + " is not in [0, " +
                                      std::to_string(model.num_dof()) + ")");
        IkOptions o;
        o.tolerance = tolerance;
        o.max_iterations = max_iterations;
        o.damping = damping;
        o.orientation = rotation.has_value();
        o.orientation_weight = orientation_weight;
        KinematicData data(model);
        py::gil_scoped_release release;
        return solve_ik(model, data, f, target, seed, o, rotation ? &*rotation : nullptr,
                        active_dofs ? &*active_dofs : nullptr);
      },
      py::arg("model"), py::arg("target"), py::arg("seed"), py::arg("frame") = -1, py::arg("rotation") = py::none(),
      py::arg("active_dofs") = py::none(), py::arg("tolerance") = 1e-4, py::arg("max_iterations") = 200,
      py::arg("damping") = 1e-2, py::arg("orientation_weight") = 0.1,
      "Damped least-squares inverse kinematics: the posture from `seed` whose `frame` (index, -1, or "
      "name) is at `target` (m), and with `rotation` (3x3) too when given; only `active_dofs` move "
      "(default all); joint limits clamp.");
}

}  // namespace manikin::py_bindings
