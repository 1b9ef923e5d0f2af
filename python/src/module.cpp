// The module `manikin._manikin`: its exceptions and the shared conversions; the bound
// concepts are in the other files of this folder (bindings.hpp).
#include "bindings.hpp"

#include <stdexcept>

namespace manikin::py_bindings {

py::object json_to_python(const nlohmann::json& j) {
  // nlohmann writes NaN and infinities as null, as result.json and evaluation.json have them.
  return py::module_::import("json").attr("loads")(py::str(j.dump()));
}

void check_size(const VecX& q, int n, const char* what) {
  if (q.size() != n)
    throw std::invalid_argument(std::string(what) + " has " + std::to_string(q.size()) + " values, the model has " +
                                std::to_string(n) + " degrees of freedom");
}

MatX rows_of(const std::vector<VecX>& qs, int n) {
  MatX out(static_cast<Eigen::Index>(qs.size()), qs.empty() ? n : qs.front().size());
  for (size_t i = 0; i < qs.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = qs[i].transpose();
  return out;
}

MatX rows_of(const std::vector<Vec3>& ps) {
  MatX out(static_cast<Eigen::Index>(ps.size()), 3);
  for (size_t i = 0; i < ps.size(); ++i) out.row(static_cast<Eigen::Index>(i)) = ps[i].transpose();
  return out;
}

std::vector<VecX> postures_from(const MatX& rows, int n, const char* what) {
  if (rows.size() > 0 && rows.cols() != n)
    throw std::invalid_argument(std::string(what) + " must be an (m x " + std::to_string(n) + ") array, got (" +
                                std::to_string(rows.rows()) + " x " + std::to_string(rows.cols()) + ")");
  std::vector<VecX> out;
  out.reserve(static_cast<size_t>(rows.rows()));
  for (Eigen::Index i = 0; i < rows.rows(); ++i) out.push_back(rows.row(i).transpose());
  return out;
}

std::vector<Vec3> points_from(const MatX& rows, const char* what) {
  if (rows.size() > 0 && rows.cols() != 3)
    throw std::invalid_argument(std::string(what) + " must be an (m x 3) array of points, got (" +
                                std::to_string(rows.rows()) + " x " + std::to_string(rows.cols()) + ")");
  std::vector<Vec3> out;
  for (Eigen::Index i = 0; i < rows.rows(); ++i) out.push_back(rows.row(i).transpose());
  return out;
}

Eigen::Matrix4d homogeneous(const Frame& f) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = f.R;
  T.topRightCorner<3, 1>() = f.p;
  return T;
}

}  // namespace manikin::py_bindings

namespace mp = manikin::py_bindings;

PYBIND11_MODULE(_manikin, m) {
  m.doc() =
      "manikin's C++ library: a virtual human in a product's CAD scene, the hand's reach planned "
      "by a greedy search that asks an advisor when it stalls, and the ergonomic evaluation. "
      "SI units (m, rad, s, N). Use it through the package `manikin` (docs/python.md).";
  m.attr("__version__") = MANIKIN_VERSION;

  // manikin.InputError: a user's input is wrong (a scenario file, a member description); it
  // carries where, as the CLI prints it: file, line, column (1-based, 0 unknown) and message.
  static mp::py::handle input_error(PyErr_NewExceptionWithDoc(
      "manikin._manikin.InputError",
      "A user's input is wrong (a scenario file, a member description). str() reads "
      "'file:line:col: error: message'; the attributes file, line, column (1-based, 0 when "
      "unknown) and message say where and what. A ValueError.",
      PyExc_ValueError, nullptr));
  m.attr("InputError") = input_error;
  mp::py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const manikin::InputError& e) {
      mp::py::object err = mp::py::reinterpret_borrow<mp::py::object>(input_error)(mp::py::str(e.what()));
      err.attr("file") = e.file();
      err.attr("line") = e.line();
      err.attr("column") = e.column();
      err.attr("message") = e.message();
      PyErr_SetObject(input_error.ptr(), err.ptr());
    } catch (const std::out_of_range& e) {
      PyErr_SetString(PyExc_IndexError, e.what());
    } catch (const std::logic_error& e) {
      // std::invalid_argument, std::domain_error, ...: a precondition the caller broke.
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  mp::bind_kinematics(m);
  mp::bind_body(m);
  mp::bind_collision(m);
  mp::bind_plan(m);
  mp::bind_evaluate(m);
}
