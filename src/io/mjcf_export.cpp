// `manikin export-mjcf`: a scenario's model written for MuJoCo's viewer (the MJCF itself is
// made by the physics layer, make_mjcf; writing files is io's).
#include "manikin/mjcf_export.hpp"

#include "manikin/result.hpp"

#include <filesystem>
#include <stdexcept>

namespace manikin {

MjcfOptions mjcf_export_options(const Scenario& scenario) {
  MjcfOptions o;
  o.model_name = scenario.name;
  o.integrator = "implicit";
  o.actuators = true;
  o.joint_damping = 2.0;
  o.mesh_files = true;
  if (scenario.start.size() == scenario.robot.model.num_dof()) o.keyframe = scenario.start;
  return o;
}

std::string write_mjcf_files(const Scenario& scenario, const std::string& out_dir) {
  return write_mjcf_files(scenario, out_dir, mjcf_export_options(scenario));
}

std::string write_mjcf_files(const Scenario& scenario, const std::string& out_dir, const MjcfOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir(out_dir.empty() ? "." : out_dir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the folder " + dir.string() + ": " + ec.message());
  const std::string xml = make_mjcf(scenario.robot, scenario.scene, options);
  if (options.mesh_files) {
    const auto files = mjcf_mesh_files(scenario.scene, options);
    if (!files.empty()) {
      fs::create_directories(dir / "meshes", ec);
      if (ec) throw std::runtime_error("cannot create the folder " + (dir / "meshes").string() + ": " + ec.message());
    }
    for (const auto& [name, bytes] : files) write_file_atomic((dir / name).string(), bytes);
  }
  const std::string path = (dir / "model.xml").string();
  write_file_atomic(path, xml);
  return path;
}

}  // namespace manikin
