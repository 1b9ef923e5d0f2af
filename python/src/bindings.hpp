// The Python bindings of manikin (docs/python.md): one file per concept, each adding its part
// of the module `manikin._manikin`; what they share is here.
#pragma once

#include "manikin/core.hpp"

#include <nlohmann/json.hpp>
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

namespace manikin::py_bindings {

namespace py = pybind11;

void bind_kinematics(py::module_& m);   // kinematics.cpp: MDH models, FK, Jacobians, IK
void bind_body(py::module_& m);         // body.cpp: robots, members, the manikin
void bind_collision(py::module_& m);    // collision.cpp: scenes, the collision world
void bind_plan(py::module_& m);         // plan.cpp: scenarios, interventions, the advisor, plans
void bind_evaluate(py::module_& m);     // evaluate.cpp: the evaluation, RULA, JSON

// JSON (nlohmann) as Python objects (dict, list, float, int, str, bool, None) through the json
// module's parser of the exact text nlohmann writes (doubles round-trip).
py::object json_to_python(const nlohmann::json& j);

// A posture from Python with the model's number of DOF, else ValueError naming `what`.
void check_size(const VecX& q, int n, const char* what);

// Postures (std::vector<VecX>) as an (m x n) array and back; n is the number of columns when
// the list is empty.
MatX rows_of(const std::vector<VecX>& qs, int n);
MatX rows_of(const std::vector<Vec3>& ps);
std::vector<VecX> postures_from(const MatX& rows, int n, const char* what);
std::vector<Vec3> points_from(const MatX& rows, const char* what);

// A 4x4 homogeneous matrix of a frame.
Eigen::Matrix4d homogeneous(const Frame& f);

}  // namespace manikin::py_bindings

#include "manikin/collision.hpp"

#include <memory>
#include <mutex>

namespace manikin::py_bindings {

// A collision world for Python: the immutable CollisionModel and one workspace, which the
// world's queries share under a mutex (each query releases the GIL first, then locks).
struct PyWorld {
  std::unique_ptr<CollisionModel> model;
  std::mutex mutex;
  std::unique_ptr<CollisionData> data;
  explicit PyWorld(std::unique_ptr<CollisionModel> m) : model(std::move(m)), data(std::make_unique<CollisionData>(*model)) {}
};

}  // namespace manikin::py_bindings
