// The body: robots (presets, user MDH tables), members of the ANSUR II population and the
// manikin scaled to them (robot.hpp, anthropometry.hpp, manikin.hpp).
#include "bindings.hpp"

#include "manikin/anthropometry.hpp"
#include "manikin/manikin.hpp"
#include "manikin/robot.hpp"

#include <stdexcept>

namespace manikin::py_bindings {

namespace {

const char* shape_kind_name(LinkShape::Kind k) {
  switch (k) {
    case LinkShape::Kind::capsule: return "capsule";
    case LinkShape::Kind::box: return "box";
    case LinkShape::Kind::sphere: return "sphere";
  }
  return "capsule";
}

}  // namespace

void bind_body(py::module_& m) {
  py::class_<LinkShape>(m, "LinkShape",
                        "The solid of one link, fixed in one frame: a capsule (segment a-b, radius), a "
                        "sphere (centre a, radius) or a box (centre a, full sizes `size`), in m.")
      .def_readonly("name", &LinkShape::name, "The body part's name.")
      .def_readonly("frame", &LinkShape::frame, "The frame it moves with.")
      .def_property_readonly("kind", [](const LinkShape& s) { return std::string(shape_kind_name(s.kind)); },
                             "'capsule', 'box' or 'sphere'.")
      .def_readonly("a", &LinkShape::a, "Capsule start / sphere or box centre (m, in the frame).")
      .def_readonly("b", &LinkShape::b, "Capsule end (m, in the frame).")
      .def_readonly("radius", &LinkShape::radius, "Capsule or sphere radius (m).")
      .def_readonly("size", &LinkShape::size, "Box full sizes (m).")
      .def("__repr__", [](const LinkShape& s) {
        return "<LinkShape '" + s.name + "' " + shape_kind_name(s.kind) + " on frame " + std::to_string(s.frame) + ">";
      });

  py::class_<Robot>(m, "Robot",
                    "A robot or the manikin: its kinematic model, the links' solids, a neutral posture.")
      .def_readwrite("name", &Robot::name, "'manikin', 'arm3dof', 'scara3r', 'mdh', ...")
      .def_property_readonly(
          "model", [](const Robot& r) -> const KinematicModel& { return r.model; }, py::return_value_policy::reference_internal,
          "The kinematic model (KinematicModel), owned by the robot.")
      .def_readonly("links", &Robot::links, "The links' solids (list of LinkShape).")
      .def_readwrite("neutral", &Robot::neutral, "A default start posture (num_dof array).")
      .def_readonly("planar", &Robot::planar, "Whether all motion is in the base x-y plane.")
      .def_readonly("allowed_contacts", &Robot::allowed_contacts, "Pairs of link indices allowed to touch.")
      .def_property_readonly("mass",
                             [](const Robot& r) {
                               double total = 0.0;
                               for (const LinkInertia& i : r.inertia) total += i.mass;
                               return total;
                             },
                             "The body's mass (kg): the sum of its parts' masses.")
      .def("__repr__", [](const Robot& r) {
        return "<Robot '" + r.name + "': " + std::to_string(r.model.num_dof()) + " DOF, " +
               std::to_string(r.links.size()) + " links>";
      });

  m.def("make_arm3dof", &make_arm3dof, py::arg("upper_arm"), py::arg("forearm"), py::arg("radius"),
        "The design paper's 3-DOF arm: shoulder yaw about the vertical, shoulder pitch (alpha = pi/2), "
        "elbow, then the hand frame; link lengths and capsule radius in m.");
  m.def("make_scara3r", &make_scara3r, py::arg("l1"), py::arg("l2"), py::arg("l3"), py::arg("width"),
        py::arg("thickness"), "The design paper's planar SCARA: three revolute joints about z, links as boxes (m).");
  m.def(
      "make_from_mdh",
      [](std::vector<MdhJoint> joints, double link_radius, int end_effector) {
        return make_from_mdh(std::move(joints), link_radius, end_effector);
      },
      py::arg("joints"), py::arg("link_radius"), py::arg("end_effector") = -1,
      "A robot from an MDH table (list of MdhJoint): a capsule of `link_radius` (m) from each frame's "
      "antecedent to the frame wherever they are apart.");

  py::class_<Member> member(m, "Member",
                            "A member of the population: sex and the ANSUR II measures (m, kg; 0 means not "
                            "measured). member_from_description makes one.");
  member.def(py::init<>(), "An empty member (every measure 0).")
      .def_readwrite("sex", &Member::sex, "'female' or 'male'.")
      .def_readwrite("description", &Member::description, "The description it was made from.");
  for (int i = 0; i < kMeasureCount; ++i) {
    const Measure measure = static_cast<Measure>(i);
    const std::string name = measure_name(measure);
    member.def_property(
        name.c_str(), [measure](const Member& x) { return x.value(measure); },
        [measure](Member& x, double v) { x.value(measure) = v; },
        (name == "weight" ? std::string("Body mass (kg).") : "The ANSUR II measure '" + name + "' (m).").c_str());
  }
  member.def("measures",
             [](const Member& x) {
               py::dict d;
               for (int i = 0; i < kMeasureCount; ++i)
                 d[measure_name(static_cast<Measure>(i))] = x.value(static_cast<Measure>(i));
               return d;
             },
             "Every measure as a dict name -> value (m, kg).")
      .def("__repr__", [](const Member& x) {
        return "<Member '" + (x.description.empty() ? x.sex : x.description) + "' stature " +
               std::to_string(x.stature) + " m>";
      });

  m.def("member_from_description", &member_from_description, py::arg("text"),
        "A member from a description: 'female P5', 'male P97.5', 'female stature 1.62 m weight 60 kg', "
        "... (docs/scenario-format.md). InputError on bad text.");
  m.def("member_at_stature", &member_at_stature, py::arg("sex"), py::arg("stature"),
        "The survey's regression on stature: the member of `sex` with that stature (m).");
  m.def("stature_at_percentile", &stature_at_percentile, py::arg("sex"), py::arg("percentile"),
        "Stature (m) at a percentile 1..99 of ANSUR II.");
  m.def("member_measures_description", &member_measures_description, py::arg("member"),
        "The member as a description that member_from_description reads back to the same measures.");

  py::class_<SegmentLengths>(m, "SegmentLengths", "A member's segment lengths, joint centre to joint centre (m).")
      .def_readonly("head", &SegmentLengths::head)
      .def_readonly("trunk", &SegmentLengths::trunk)
      .def_readonly("upper_arm", &SegmentLengths::upper_arm)
      .def_readonly("forearm", &SegmentLengths::forearm)
      .def_readonly("hand", &SegmentLengths::hand)
      .def_readonly("palm", &SegmentLengths::palm)
      .def_readonly("thigh", &SegmentLengths::thigh)
      .def_readonly("shank", &SegmentLengths::shank)
      .def_readonly("foot", &SegmentLengths::foot)
      .def_readonly("shoulder_breadth", &SegmentLengths::shoulder_breadth)
      .def_readonly("hip_width", &SegmentLengths::hip_width)
      .def_readonly("shoulder_height", &SegmentLengths::shoulder_height)
      .def_readonly("hip_height", &SegmentLengths::hip_height)
      .def_readonly("knee_height", &SegmentLengths::knee_height)
      .def_readonly("ankle_height", &SegmentLengths::ankle_height);
  m.def("segment_lengths", &segment_lengths, py::arg("member"), "The member's segment lengths (SegmentLengths, m).");

  m.def("make_manikin", &make_manikin, py::arg("member"),
        "The 28-DOF whole-body manikin scaled to a member (Robot): 15 capsule body parts, de Leva "
        "masses, end effector r_hand; standing upright at q = 0 with the pelvis at the origin.");
  m.def("manikin_posture", &manikin_posture, py::arg("model"), py::arg("name"),
        "A named posture of the manikin ('standing' or 'sitting') as a num_dof array.");
  m.def("manikin_joint_group", &manikin_joint_group, py::arg("model"), py::arg("name"),
        "The DOF indices of a joint group (right_arm, left_arm, torso, neck, right_leg, left_leg) or "
        "of one joint; empty for another name.");
  m.def(
      "place_manikin",
      [](Robot& robot, const Vec3& floor_point, double facing, bool sitting, double seat_height) {
        return place_manikin(robot, floor_point, facing, sitting, seat_height);
      },
      py::arg("robot"), py::arg("floor_point"), py::arg("facing") = 0.0, py::arg("sitting") = false,
      py::arg("seat_height") = 0.0,
      "Places a manikin (in place): the pelvis above `floor_point` (m), turned by `facing` (rad) about "
      "the vertical, standing or sitting on a seat `seat_height` high (0: the member's default). "
      "Returns the seat height used (0 standing).");
  m.def(
      "manikin_balance",
      [](const Robot& robot, const VecX& q) {
        check_size(q, robot.model.num_dof(), "q");
        const Balance b = manikin_balance(robot, q);
        return py::make_tuple(b.com, b.margin);
      },
      py::arg("robot"), py::arg("q"),
      "The manikin's balance at q: (centre of mass (3,) in m, margin of its ground projection inside "
      "the feet's support in m, > 0 inside).");
}

}  // namespace manikin::py_bindings
