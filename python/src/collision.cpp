// Scenes and the collision world: obstacles, in_collision, min_distance, motions and paths
// (scene.hpp, collision.hpp). Every query releases the GIL.
#include "bindings.hpp"

#include "manikin/collision.hpp"
#include "manikin/scene.hpp"

#include <stdexcept>

namespace manikin::py_bindings {

namespace {

const char* obstacle_kind_name(Obstacle::Kind k) {
  switch (k) {
    case Obstacle::Kind::box: return "box";
    case Obstacle::Kind::sphere: return "sphere";
    case Obstacle::Kind::mesh: return "mesh";
  }
  return "box";
}

std::vector<std::array<int, 3>> triangles_from(const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic>& t, size_t vertices) {
  if (t.size() > 0 && t.cols() != 3)
    throw std::invalid_argument("triangles must be an (m x 3) array of vertex indices");
  std::vector<std::array<int, 3>> out;
  for (Eigen::Index i = 0; i < t.rows(); ++i) {
    std::array<int, 3> tri{t(i, 0), t(i, 1), t(i, 2)};
    for (int v : tri)
      if (v < 0 || static_cast<size_t>(v) >= vertices)
        throw std::invalid_argument("triangle " + std::to_string(i) + " names vertex " + std::to_string(v) + " of " +
                                    std::to_string(vertices));
    out.push_back(tri);
  }
  return out;
}

const Obstacle& add(Scene& s, Obstacle o) {
  for (const Obstacle& x : s.obstacles)
    if (x.name == o.name) throw std::invalid_argument("the scene already has an obstacle named '" + o.name + "'");
  s.obstacles.push_back(std::move(o));
  return s.obstacles.back();
}

}  // namespace

void bind_collision(py::module_& m) {
  py::class_<Obstacle>(m, "Obstacle", "One solid of the scene: a box, a sphere or a triangle mesh (m).")
      .def_readonly("name", &Obstacle::name, "Its name (unique in the scene).")
      .def_property_readonly("kind", [](const Obstacle& o) { return std::string(obstacle_kind_name(o.kind)); },
                             "'box', 'sphere' or 'mesh'.")
      .def_property_readonly("pose", [](const Obstacle& o) { return Eigen::Matrix4d(o.pose.matrix()); },
                             "Its placement (4x4): a box's centre and axes, a sphere's centre, a mesh's frame.")
      .def_property_readonly("center", [](const Obstacle& o) { return Vec3(o.pose.translation()); },
                             "The placement's origin (m).")
      .def_readonly("size", &Obstacle::size, "A box's full sizes (m).")
      .def_readonly("radius", &Obstacle::radius, "A sphere's radius (m).")
      .def_property_readonly("num_triangles", [](const Obstacle& o) { return o.triangles.size(); },
                             "A mesh's triangle count (0 for a box or a sphere).")
      .def("contains", [](const Obstacle& o, const Vec3& p) { return obstacle_contains(o, p); }, py::arg("point"),
           "Whether the point (world, m) lies inside the solid.")
      .def("__repr__", [](const Obstacle& o) {
        return "<Obstacle '" + o.name + "' " + obstacle_kind_name(o.kind) + ">";
      });

  py::class_<Scene>(m, "Scene", "The environment: a list of obstacles (m).")
      .def(py::init<>(), "An empty scene.")
      .def_readonly("obstacles", &Scene::obstacles, "The obstacles (copies).")
      .def("obstacle_names",
           [](const Scene& s) {
             std::vector<std::string> out;
             for (const Obstacle& o : s.obstacles) out.push_back(o.name);
             return out;
           },
           "The obstacles' names, in order.")
      .def(
          "add_box",
          [](Scene& s, const std::string& name, const Vec3& center, const Vec3& size, std::optional<Mat3> rotation) {
            if (!(size.array() > 0).all()) throw std::invalid_argument("box '" + name + "': sizes must be positive");
            return add(s, make_box(name, center, size, rotation ? *rotation : Mat3::Identity()));
          },
          py::arg("name"), py::arg("center"), py::arg("size"), py::arg("rotation") = py::none(),
          "Adds a box: centre (m), full sizes (m), axes `rotation` (3x3, default the world's). Returns it.")
      .def(
          "add_sphere",
          [](Scene& s, const std::string& name, const Vec3& center, double radius) {
            if (!(radius > 0)) throw std::invalid_argument("sphere '" + name + "': radius must be positive");
            return add(s, make_sphere(name, center, radius));
          },
          py::arg("name"), py::arg("center"), py::arg("radius"), "Adds a sphere (m). Returns it.")
      .def(
          "add_cylinder",
          [](Scene& s, const std::string& name, const Vec3& center, double radius, double length, const Vec3& axis) {
            return add(s, make_cylinder(name, center, radius, length, axis));
          },
          py::arg("name"), py::arg("center"), py::arg("radius"), py::arg("length"), py::arg("axis"),
          "Adds a cylinder (a convex polyhedron containing it) along `axis` through `center` (m). Returns it.")
      .def(
          "add_mesh",
          [](Scene& s, const std::string& name, const MatX& vertices,
             const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic>& triangles) {
            std::vector<Vec3> v = points_from(vertices, "vertices");
            auto t = triangles_from(triangles, v.size());
            if (t.empty()) throw std::invalid_argument("mesh '" + name + "' has no triangles");
            return add(s, make_mesh(name, std::move(v), std::move(t)));
          },
          py::arg("name"), py::arg("vertices"), py::arg("triangles"),
          "Adds a triangle mesh: vertices (m x 3, m, world) and triangles (k x 3 vertex indices). Returns it.")
      .def("nearest_obstacle", [](const Scene& s, const Vec3& p) { return nearest_obstacle(s, p); }, py::arg("point"),
           "The name of the obstacle nearest to the point ('' for an empty scene).")
      .def("__len__", [](const Scene& s) { return s.obstacles.size(); })
      .def("__repr__", [](const Scene& s) { return "<Scene: " + std::to_string(s.obstacles.size()) + " obstacles>"; });

  py::class_<PyWorld>(m, "World",
                      "A robot in a scene for collision queries (FCL): postures, straight joint-space "
                      "motions at the continuous-motion resolution, whole paths. Queries release the GIL; "
                      "a world's queries run one at a time.")
      .def(py::init([](Robot robot, Scene scene, bool self_collision, double resolution) {
             if (!(resolution >= kMinResolution && resolution <= kMaxResolution))
               throw std::invalid_argument("resolution must be in [1e-6, 0.1] m, got " + std::to_string(resolution));
             CollisionOptions o;
             o.self_collision = self_collision;
             o.resolution = resolution;
             return std::make_unique<PyWorld>(std::make_unique<CollisionModel>(std::move(robot), std::move(scene), o));
           }),
           py::arg("robot"), py::arg("scene"), py::arg("self_collision") = false, py::arg("resolution") = 0.002,
           "The world of `robot` in `scene`; with `self_collision` also non-adjacent links against each "
           "other; `resolution` (m): no point of the robot moves more than this between two checks of a motion.")
      .def_property_readonly(
          "robot", [](const PyWorld& w) -> const Robot& { return w.model->robot(); },
          py::return_value_policy::reference_internal, "The robot (Robot).")
      .def_property_readonly(
          "model", [](const PyWorld& w) -> const KinematicModel& { return w.model->kinematics(); },
          py::return_value_policy::reference_internal, "The robot's kinematic model.")
      .def_property_readonly(
          "scene", [](const PyWorld& w) -> const Scene& { return w.model->scene(); },
          py::return_value_policy::reference_internal, "The scene (Scene).")
      .def_property_readonly("self_collision", [](const PyWorld& w) { return w.model->options().self_collision; },
                             "Whether links are checked against each other.")
      .def_property_readonly("resolution", [](const PyWorld& w) { return w.model->options().resolution; },
                             "The continuous-motion resolution (m).")
      .def(
          "in_collision",
          [](PyWorld& w, const VecX& q) {
            check_size(q, w.model->kinematics().num_dof(), "q");
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(w.mutex);
            return in_collision(*w.model, *w.data, q);
          },
          py::arg("q"), "True when the robot at posture q touches the scene (or itself, with self_collision).")
      .def(
          "min_distance",
          [](PyWorld& w, const VecX& q) {
            check_size(q, w.model->kinematics().num_dof(), "q");
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(w.mutex);
            return min_distance(*w.model, *w.data, q);
          },
          py::arg("q"), "The smallest distance (m) between the robot at q and the scene (and itself); 0 in contact.")
      .def(
          "colliding_parts",
          [](PyWorld& w, const VecX& q) {
            check_size(q, w.model->kinematics().num_dof(), "q");
            std::vector<CollidingPair> pairs;
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(w.mutex);
              pairs = colliding_parts(*w.model, *w.data, q);
            }
            py::list out;
            for (const CollidingPair& p : pairs) out.append(py::make_tuple(p.part, p.other, p.self));
            return out;
          },
          py::arg("q"),
          "What collides at q: a list of (body part, obstacle or other part, is_self_collision) tuples.")
      .def(
          "motion_is_free",
          [](PyWorld& w, const VecX& q0, const VecX& q1) {
            const int n = w.model->kinematics().num_dof();
            check_size(q0, n, "q0");
            check_size(q1, n, "q1");
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(w.mutex);
            return motion_is_free(*w.model, *w.data, q0, q1);
          },
          py::arg("q0"), py::arg("q1"),
          "Whether the straight joint-space motion q0 -> q1 is free at the resolution (q1 checked, q0 not).")
      .def(
          "path_is_free",
          [](PyWorld& w, const MatX& path) {
            std::vector<VecX> p = postures_from(path, w.model->kinematics().num_dof(), "path");
            py::gil_scoped_release release;
            std::lock_guard<std::mutex> lock(w.mutex);
            return path_is_free(*w.model, *w.data, p);
          },
          py::arg("path"), "Dense re-check of a path (an (m x num_dof) array): every posture and every segment free.")
      .def("__repr__", [](const PyWorld& w) {
        return "<World: " + w.model->robot().name + " in " + std::to_string(w.model->scene().obstacles.size()) +
               " obstacles>";
      });
}

}  // namespace manikin::py_bindings
