// STEP and IGES scenes through Open CASCADE (cad_file.hpp): a real AP214 file, assemblies the
// tests write with Open CASCADE itself (names, placements, units, colours), scenarios that use
// them and plan, and malformed files.
#include "manikin/cad_file.hpp"
#include "manikin/collision.hpp"
#include "manikin/path.hpp"
#include "manikin/scenario_file.hpp"
#include "manikin/study.hpp"

#include "cli_util.hpp"
#include "support.hpp"

#include <BRepAlgoAPI_Cut.hxx>
#include <BRepBuilderAPI_MakeEdge.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESControl_Writer.hxx>
#include <Interface_Static.hxx>
#include <Quantity_Color.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <STEPControl_Writer.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_ColorTool.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <gp_Ax2.hxx>
#include <gp_Trsf.hxx>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>

using namespace manikin;
namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

fs::path temp_dir() { return test_support::test_folder("cad"); }
void write(const fs::path& p, const std::string& bytes) { test_support::write_text(p, bytes); }

Eigen::AlignedBox3d bounds(const Obstacle& o) {
  Eigen::AlignedBox3d b;
  for (const Vec3& v : o.vertices) b.extend(o.pose * v);
  return b;
}

// The volume a closed, outward-wound triangle mesh encloses (divergence theorem).
double mesh_volume(const Obstacle& o) {
  double v = 0.0;
  for (const auto& t : o.triangles) {
    const Vec3 a = o.pose * o.vertices[static_cast<size_t>(t[0])];
    const Vec3 b = o.pose * o.vertices[static_cast<size_t>(t[1])];
    const Vec3 c = o.pose * o.vertices[static_cast<size_t>(t[2])];
    v += a.dot(b.cross(c)) / 6.0;
  }
  return v;
}

const CadPart* find_part(const CadFile& f, const std::string& name) {
  for (const CadPart& p : f.parts)
    if (p.obstacle.name == name) return &p;
  return nullptr;
}

// ---- files written with Open CASCADE -------------------------------------------------------

struct PartSpec {
  std::string product;                // the part's (product's) name
  TopoDS_Shape shape;                 // in mm
  std::vector<gp_Trsf> placements;    // one instance each, in mm
  std::optional<std::array<double, 3>> color;
};

// An XCAF assembly "product-assembly" of the parts, written as STEP AP214 in mm.
void write_step_assembly(const fs::path& path, const std::vector<PartSpec>& parts) {
  Handle(TDocStd_Document) doc;
  XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
  XCAFDoc_DocumentTool::SetLengthUnit(doc, 0.001);  // the document in mm
  const Handle(XCAFDoc_ShapeTool) shapes = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  const Handle(XCAFDoc_ColorTool) colors = XCAFDoc_DocumentTool::ColorTool(doc->Main());
  const TDF_Label assembly = shapes->NewShape();
  TDataStd_Name::Set(assembly, "product-assembly");
  for (const PartSpec& p : parts) {
    const TDF_Label part = shapes->AddShape(p.shape, false);
    TDataStd_Name::Set(part, TCollection_ExtendedString(p.product.c_str()));
    if (p.color) colors->SetColor(part, Quantity_Color((*p.color)[0], (*p.color)[1], (*p.color)[2], Quantity_TOC_sRGB), XCAFDoc_ColorSurf);
    for (const gp_Trsf& t : p.placements) shapes->AddComponent(assembly, part, TopLoc_Location(t));
  }
  shapes->UpdateAssemblies();
  Interface_Static::SetCVal("write.step.unit", "MM");
  STEPCAFControl_Writer writer;
  ASSERT_TRUE(writer.Transfer(doc, STEPControl_AsIs));
  ASSERT_EQ(writer.Write(path.string().c_str()), IFSelect_RetDone);
  doc->Close();
}

// The housing: a 100 x 80 x 60 mm box with 5 mm walls and a 30 x 30 mm opening in its front
// wall (x = 0..5 mm): exact volume 100*80*60 - 90*70*50 - 5*30*30 = 160 500 mm^3.
TopoDS_Shape housing_shape() {
  const TopoDS_Shape outer = BRepPrimAPI_MakeBox(gp_Pnt(0, 0, 0), 100, 80, 60).Shape();
  const TopoDS_Shape inner = BRepPrimAPI_MakeBox(gp_Pnt(5, 5, 5), 90, 70, 50).Shape();
  const TopoDS_Shape opening = BRepPrimAPI_MakeBox(gp_Pnt(-1, 25, 15), 7, 30, 30).Shape();
  const TopoDS_Shape hollow = BRepAlgoAPI_Cut(outer, inner).Shape();
  return BRepAlgoAPI_Cut(hollow, opening).Shape();
}
constexpr double kHousingVolumeMm3 = 100.0 * 80 * 60 - 90.0 * 70 * 50 - 5.0 * 30 * 30;

// housing (at the origin), bracket (20 x 10 x 40 mm, turned 90 deg about z and moved to
// (30, 100, 0) mm: x 20..30, y 100..120, z 0..40 mm) and two screws (r 3, h 10 mm cylinders at
// (50, 40, 60) and (70, 40, 60) mm: the same product twice).
std::vector<PartSpec> demo_parts() {
  gp_Trsf bracket;
  gp_Trsf turn;
  turn.SetRotation(gp_Ax1(gp_Pnt(0, 0, 0), gp_Dir(0, 0, 1)), kPi / 2);
  gp_Trsf move;
  move.SetTranslation(gp_Vec(30, 100, 0));
  bracket = move * turn;
  gp_Trsf s1, s2;
  s1.SetTranslation(gp_Vec(50, 40, 60));
  s2.SetTranslation(gp_Vec(70, 40, 60));
  return {{"housing", housing_shape(), {gp_Trsf()}, std::array<double, 3>{0.8, 0.8, 0.8}},
          {"bracket", BRepPrimAPI_MakeBox(20, 10, 40).Shape(), {bracket}, std::array<double, 3>{0.1, 0.6, 0.2}},
          {"screw", BRepPrimAPI_MakeCylinder(3, 10).Shape(), {s1, s2}, std::nullopt}};
}

fs::path shared_step() {
  return fs::path(MANIKIN_SOURCE_DIR) / ".." / "shared" / "data" / "cad" / "red_cube_blue_cylinder.step";
}

}  // namespace

// ---- a real STEP AP214 file ------------------------------------------------------------------

TEST(CadFile, RealStepFileColoursVolumesAndBoxes) {
  const fs::path file = shared_step();
  if (!fs::exists(file)) GTEST_SKIP() << file << " is absent: skipping the real STEP AP214 file";
  CadFileOptions opt;
  opt.linear_deflection = 0.01e-3;  // 10 um
  const CadFile f = load_cad_file(file.string(), opt);
  EXPECT_EQ(f.format, "STEP");
  EXPECT_DOUBLE_EQ(f.file_unit, 1.0);  // the file is in metres
  ASSERT_EQ(f.parts.size(), 2u);
  const CadPart* cube = find_part(f, "red_cube");
  const CadPart* cyl = find_part(f, "blue_cylinder");
  ASSERT_TRUE(cube && cyl) << f.parts[0].obstacle.name << ", " << f.parts[1].obstacle.name;

  // The cube: 10 mm, x -10..0, y 0..10, z 0..10 mm; planar faces are exact.
  const auto bc = bounds(cube->obstacle);
  EXPECT_LT((bc.min() - Vec3(-0.01, 0, 0)).norm(), 1e-9);
  EXPECT_LT((bc.max() - Vec3(0, 0.01, 0.01)).norm(), 1e-9);
  EXPECT_NEAR(mesh_volume(cube->obstacle), 1e-6, 1e-15);
  EXPECT_NEAR(cube->exact_volume, 1e-6, 1e-15);
  EXPECT_EQ(cube->triangles, 12u);

  // The cylinder: r 5 mm, 10 mm high, axis at (10, 5) mm. Its tessellation is inscribed: each
  // chord's sagitta is at most the deflection d, so the box may lack d per side and the
  // volume at most (4/3) d / r of it (the segments cut off: 2/3 sagitta x chord each).
  const double d = opt.linear_deflection, r = 5e-3;
  const auto by = bounds(cyl->obstacle);
  EXPECT_LT((by.min() - Vec3(0.005, 0, 0)).cwiseAbs().maxCoeff(), d + 1e-9);
  EXPECT_LT((by.max() - Vec3(0.015, 0.01, 0.01)).cwiseAbs().maxCoeff(), d + 1e-9);
  const double exact = kPi * 25 * 10 * 1e-9;
  EXPECT_NEAR(cyl->exact_volume, exact, exact * 1e-6);
  const double v = mesh_volume(cyl->obstacle);
  EXPECT_LE(v, exact * (1 + 1e-9));
  EXPECT_GE(v, exact * (1 - 4.0 / 3.0 * d / r));
  EXPECT_GT(cyl->triangles, 100u);  // 10 um on a 5 mm radius: over 100 sides

  // At the default deflection (0.5 mm, 0.5 rad) the same bound holds, with far fewer triangles.
  const CadFile coarse = load_cad_file(file.string());
  const CadPart* cc = find_part(coarse, "blue_cylinder");
  ASSERT_TRUE(cc);
  EXPECT_LT(cc->triangles, cyl->triangles);
  EXPECT_GE(mesh_volume(cc->obstacle), exact * (1 - 4.0 / 3.0 * 0.5e-3 / r));
  EXPECT_LE(mesh_volume(cc->obstacle), exact * (1 + 1e-9));

  // The colours: COLOUR_RGB (0.867, 0.322, 0.157) on the cube's faces, (0.231, 0.380, 0.706)
  // on the cylinder's.
  ASSERT_TRUE(cube->obstacle.color && cyl->obstacle.color);
  const auto& red = *cube->obstacle.color;
  const auto& blue = *cyl->obstacle.color;
  EXPECT_NEAR(red[0], 0.8666666746, 1e-4);
  EXPECT_NEAR(red[1], 0.3215686381, 1e-4);
  EXPECT_NEAR(red[2], 0.1568627506, 1e-4);
  EXPECT_NEAR(blue[0], 0.2313725501, 1e-4);
  EXPECT_NEAR(blue[1], 0.380392164, 1e-4);
  EXPECT_NEAR(blue[2], 0.7058823705, 1e-4);
}

// ---- assemblies written with Open CASCADE ------------------------------------------------------

TEST(CadFile, AssemblyNamesPlacementsUnitsAndColours) {
  const fs::path d = temp_dir();
  write_step_assembly(d / "product.step", demo_parts());
  {
    std::ifstream in(d / "product.step");
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    ASSERT_NE(text.find(".MILLI."), std::string::npos) << "the file is not in mm";
  }
  const CadFile f = load_cad_file((d / "product.step").string());
  EXPECT_NEAR(f.file_unit, 0.001, 1e-15);
  EXPECT_EQ(f.file_unit_name, "mm");
  ASSERT_EQ(f.parts.size(), 4u);
  EXPECT_EQ(f.all_parts, (std::vector<std::string>{"housing", "bracket", "screw-1", "screw-2"}));
  EXPECT_EQ(f.parts[1].path, "product-assembly/bracket");

  // The housing: mm in the file, m here; its opening leaves the exact volume.
  const CadPart* housing = find_part(f, "housing");
  ASSERT_TRUE(housing);
  const auto bh = bounds(housing->obstacle);
  EXPECT_LT((bh.min() - Vec3(0, 0, 0)).norm(), 1e-9);
  EXPECT_LT((bh.max() - Vec3(0.1, 0.08, 0.06)).norm(), 1e-9);
  EXPECT_NEAR(housing->exact_volume, kHousingVolumeMm3 * 1e-9, 1e-15);
  EXPECT_NEAR(mesh_volume(housing->obstacle), kHousingVolumeMm3 * 1e-9, 1e-12);  // planar: exact
  // The opening: its middle is outside the solid, the wall beside it inside.
  EXPECT_FALSE(obstacle_contains(housing->obstacle, Vec3(0.0025, 0.04, 0.03)));
  EXPECT_TRUE(obstacle_contains(housing->obstacle, Vec3(0.0025, 0.015, 0.03)));
  EXPECT_FALSE(obstacle_contains(housing->obstacle, Vec3(0.05, 0.04, 0.03)));  // the hollow inside

  // The bracket, placed by its instance's TopLoc_Location: turned 90 deg about z, moved.
  const CadPart* bracket = find_part(f, "bracket");
  ASSERT_TRUE(bracket);
  const auto bb = bounds(bracket->obstacle);
  EXPECT_LT((bb.min() - Vec3(0.02, 0.1, 0)).norm(), 1e-9);
  EXPECT_LT((bb.max() - Vec3(0.03, 0.12, 0.04)).norm(), 1e-9);
  EXPECT_NEAR(mesh_volume(bracket->obstacle), 20 * 10 * 40 * 1e-9, 1e-15);

  // The screws: one product twice, numbered in the tree's order, each where its instance is.
  const CadPart* s1 = find_part(f, "screw-1");
  const CadPart* s2 = find_part(f, "screw-2");
  ASSERT_TRUE(s1 && s2);
  EXPECT_NEAR(bounds(s1->obstacle).center().x(), 0.05, 1e-6);
  EXPECT_NEAR(bounds(s2->obstacle).center().x(), 0.07, 1e-6);
  EXPECT_NEAR(bounds(s2->obstacle).min().z(), 0.06, 1e-9);

  // Colours as set on the parts; the screws have none.
  ASSERT_TRUE(bracket->obstacle.color);
  EXPECT_NEAR((*bracket->obstacle.color)[1], 0.6, 1e-3);
  EXPECT_NEAR((*housing->obstacle.color)[0], 0.8, 1e-3);
  EXPECT_FALSE(s1->obstacle.color);

  // `parts`: a unique name, or the name the copies share.
  CadFileOptions some;
  some.parts = {"bracket", "screw"};
  const CadFile g = load_cad_file((d / "product.step").string(), some);
  ASSERT_EQ(g.parts.size(), 3u);
  EXPECT_EQ(g.parts[0].obstacle.name, "bracket");
  EXPECT_EQ(g.parts[1].obstacle.name, "screw-1");
  EXPECT_EQ(g.parts[2].obstacle.name, "screw-2");
  EXPECT_EQ(g.all_parts.size(), 4u);

  // A unit replacing the file's (mm -> cm: ten times larger), a scale and a placement.
  CadFileOptions cm;
  cm.unit = 0.01;
  cm.parts = {"bracket"};
  cm.scale = 0.5;
  cm.pose.translation() = Vec3(1, 0, 0);
  const CadFile h = load_cad_file((d / "product.step").string(), cm);
  const auto bcm = bounds(h.parts.at(0).obstacle);
  EXPECT_LT((bcm.min() - Vec3(1 + 0.1, 0.5, 0)).norm(), 1e-9);
  EXPECT_LT((bcm.max() - Vec3(1 + 0.15, 0.6, 0.2)).norm(), 1e-9);
}

TEST(CadFile, IgesFileWrittenByOpenCascade) {
  const fs::path d = temp_dir();
  IGESControl_Controller::Init();
  IGESControl_Writer writer("MM", 1);  // mm, B-rep solids (MSBO)
  gp_Trsf t;
  t.SetTranslation(gp_Vec(200, 0, 0));
  ASSERT_TRUE(writer.AddShape(BRepPrimAPI_MakeBox(40, 30, 20).Shape()));
  ASSERT_TRUE(writer.AddShape(BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(200, 0, 0), gp_Dir(0, 0, 1)), 10, 50).Shape()));
  writer.ComputeModel();
  ASSERT_TRUE(writer.Write((d / "parts.igs").string().c_str()));

  CadFileOptions opt;
  opt.linear_deflection = 0.05e-3;
  const CadFile f = load_cad_file((d / "parts.igs").string(), opt);
  EXPECT_EQ(f.format, "IGES");
  EXPECT_NEAR(f.file_unit, 0.001, 1e-12);
  ASSERT_EQ(f.parts.size(), 2u);
  Eigen::AlignedBox3d box = bounds(f.parts[0].obstacle), cyl = bounds(f.parts[1].obstacle);
  if (box.max().x() > cyl.max().x()) std::swap(box, cyl);
  EXPECT_LT((box.min() - Vec3(0, 0, 0)).norm(), 1e-7);
  EXPECT_LT((box.max() - Vec3(0.04, 0.03, 0.02)).norm(), 1e-7);
  EXPECT_LT((cyl.min() - Vec3(0.19, -0.01, 0)).cwiseAbs().maxCoeff(), 0.06e-3);
  EXPECT_LT((cyl.max() - Vec3(0.21, 0.01, 0.05)).cwiseAbs().maxCoeff(), 0.06e-3);
  for (const CadPart& p : f.parts) EXPECT_GT(p.triangles, 0u);

  // Three parameters of the box's faces damaged (a fuzzer's find): Open CASCADE 7.6's IGES
  // reader dereferences a null entity inside ReadFile and dies of SIGSEGV. The reader runs in
  // its own process, so this is an InputError here.
  std::ifstream in(d / "parts.igs", std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::vector<std::pair<std::string, std::string>> damage = {
      {"508,4,0,17,5,0,0,0,17,6,1,0,0,17,7,1,0,0,17,8,0,0;", "508,4,0,17,5,0R0,0,17,6,1,0,0,17,7,1,0,0,17,8,0,0;"},
      {"510,59,1,1,67; ", "510,59,,,1,67; "},
      {"190,61,63,65;", "690,61,63,65;"}};
  for (const auto& [from, to] : damage) {
    const size_t at = text.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    text.replace(at, from.size(), to);
  }
  write(d / "damaged.igs", text);
  try {
    load_cad_file((d / "damaged.igs").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("damaged.igs"), std::string::npos) << e.what();
#if defined(MANIKIN_ASAN)
    // AddressSanitizer's own handler takes the child's SIGSEGV, reports it and exits with 1.
    EXPECT_NE(std::string(e.what()).find("the CAD reader stopped without an answer (exit status 1)"), std::string::npos)
        << e.what();
#else
    EXPECT_NE(std::string(e.what()).find("Open CASCADE crashed reading the file (signal 11"), std::string::npos) << e.what();
#endif
  }
}

// ---- scenarios ----------------------------------------------------------------------------

TEST(CadFile, ScenarioExpandsPartsAndPlansAroundThem) {
  const fs::path d = temp_dir();
  write_step_assembly(d / "product.step", demo_parts());
  // The paper's 3-DOF arm (examples/paper/arm3dof-concave.yaml) with the product placed across
  // its way to the target: SOO stalls against the housing and the escape takes it around.
  const std::string yaml = R"(name: cad-scene
units: {length: cm, angle: deg}
robot: {preset: arm3dof, links: [40, 30], radius: 2.5}
start: [25, 20, 105]
target: [50, -18, 28]
tolerance: 2
obstacles:
  - {type: mesh, file: product.step, parts: [housing, bracket], deflection: 0.2 mm, position: [30, -20, 15]}
  - {type: box, name: floor, center: [0, 0, -60], size: [100, 100, 2]}
planner: {algorithm: soo-auto, step: 0.1 rad, resolution: 0.2}
)";
  write(d / "s.yaml", yaml);
  const Scenario s = load_scenario((d / "s.yaml").string());
  ASSERT_EQ(s.scene.obstacles.size(), 3u);
  EXPECT_EQ(s.scene.obstacles[0].name, "housing");
  EXPECT_EQ(s.scene.obstacles[1].name, "bracket");
  EXPECT_EQ(s.scene.obstacles[2].name, "floor");
  // The file's mm, whatever the scenario's cm: the bracket at x 20..30, y 100..120 mm, moved
  // by (30, -20, 15) cm.
  const auto bb = bounds(s.scene.obstacles[1]);
  EXPECT_NEAR(bb.min().x(), 0.32, 1e-9);
  EXPECT_NEAR(bb.max().y(), 0.12 - 0.20, 1e-9);
  EXPECT_NEAR(bb.min().z(), 0.15, 1e-9);

  CollisionModel world(s.robot, s.scene, s.collision);
  check_scenario_world(s, world);
  const PlanResult r = plan_scenario(s, world);
  EXPECT_EQ(r.status, PlanStatus::reached);
  EXPECT_GE(r.stalls.size(), 1u);  // the parts were in the way
  EXPECT_TRUE(r.collision_free);
  // The hand's path is free against the parts alone, checked densely.
  Scene parts;
  parts.obstacles = {s.scene.obstacles[0], s.scene.obstacles[1]};
  CollisionModel only_parts(s.robot, parts, s.collision);
  CollisionData data(only_parts);
  EXPECT_TRUE(path_is_free(only_parts, data, r.path));
  for (const Vec3& p : end_effector_trace(only_parts, r.path))
    for (const Obstacle& o : parts.obstacles) EXPECT_FALSE(obstacle_contains(o, p)) << o.name;

  // A visibility component may name a part.
  std::string with_eval = yaml + "evaluation: {visibility: {component: bracket}}\n";
  write(d / "e.yaml", with_eval);
  EXPECT_NO_THROW(load_scenario((d / "e.yaml").string()));

  // `manikin plan` on it.
  const cli_util::Outcome out = cli_util::run_in(d, MANIKIN_CLI, "plan s.yaml --out out");
#if defined(MANIKIN_ASAN) || defined(MANIKIN_TSAN)
  EXPECT_TRUE(out.status == 0 || out.status == 3) << out.err;  // the escape's time budget buys less under them
#else
  EXPECT_EQ(out.status, 0) << out.err;
#endif
  EXPECT_TRUE(fs::exists(d / "out" / "path.svg")) << out.out << out.err;
  // result.json reports the scene as read: each part and its tessellation's triangle count.
  const nlohmann::json j = nlohmann::json::parse(cli_util::slurp(d / "out" / "result.json"));
  ASSERT_EQ(j.at("obstacles").size(), 3u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(j["obstacles"][i]["name"], s.scene.obstacles[i].name);
    EXPECT_EQ(j["obstacles"][i]["kind"], "mesh");
    EXPECT_EQ(j["obstacles"][i]["triangles"].get<size_t>(), s.scene.obstacles[i].triangles.size());
    EXPECT_GT(s.scene.obstacles[i].triangles.size(), 10u);
  }
  EXPECT_EQ(j["obstacles"][2]["kind"], "box");
}

TEST(CadFile, ScenarioErrorsAreLocated) {
  const fs::path d = temp_dir();
  write_step_assembly(d / "product.step", demo_parts());
  // The error is at `line` (1-based), at the first `token` of that line.
  const auto fails = [&](const std::string& obstacle, int line, const std::string& token, const std::vector<std::string>& words) {
    const std::string yaml = "robot: {preset: arm3dof, links: [0.3, 0.25], radius: 0.01}\n"
                             "target: [0, 0.4, 0]\n"
                             "obstacles:\n"
                             "  - " + obstacle + "\n";
    size_t from = 0;
    for (int l = 1; l < line; ++l) from = yaml.find('\n', from) + 1;
    const std::string text_line = yaml.substr(from, yaml.find('\n', from) - from);
    ASSERT_NE(text_line.find(token), std::string::npos) << token;
    const int column = static_cast<int>(text_line.find(token)) + 1;
    write(d / "bad.yaml", yaml);
    try {
      load_scenario((d / "bad.yaml").string());
      ADD_FAILURE() << "no error for " << obstacle;
    } catch (const InputError& e) {
      EXPECT_EQ(e.line(), line) << e.what();
      EXPECT_EQ(e.column(), column) << e.what();
      for (const std::string& w : words) EXPECT_NE(std::string(e.what()).find(w), std::string::npos) << e.what() << "\nlacks: " << w;
    }
  };
  // A part the file does not have: at that item, with the closest name.
  fails("{type: mesh, file: product.step, parts: [housing, braket]}", 4, "braket",
        {"bad.yaml:4:", "CAD file 'product.step'", "no part named 'braket'", "did you mean 'bracket'"});
  // Garbage bytes named .step.
  write(d / "garbage.step", std::string("\x7f\x45\x4c\x46\x02\x01\x01 garbage \xff\xfe bytes\n", 26));
  fails("{type: mesh, file: garbage.step}", 4, "garbage.step", {"bad.yaml:4:", "CAD file 'garbage.step'", "not a STEP file"});
  // An empty file.
  write(d / "empty.stp", "");
  fails("{type: mesh, file: empty.stp}", 4, "empty.stp", {"CAD file 'empty.stp'", "is empty"});
  // A truncated STEP: the first half of a real one.
  {
    std::ifstream in(d / "product.step", std::ios::binary);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    write(d / "half.step", text.substr(0, text.size() / 2));
  }
  fails("{type: mesh, file: half.step}", 4, "half.step", {"CAD file 'half.step'", "truncated"});
  // A STEP whose entities are garbage between a good header and end.
  write(d / "inside.step", "ISO-10303-21;\nHEADER;\nthis is ( not ; STEP\nENDSEC;\nDATA;\n#1 = FOO(\n((;\nENDSEC;\nEND-ISO-10303-21;\n");
  fails("{type: mesh, file: inside.step}", 4, "inside.step", {"CAD file 'inside.step'"});
  // A STEP with no solid or surface: one edge.
  {
    Interface_Static::SetCVal("write.step.unit", "MM");
    STEPControl_Writer w;
    ASSERT_EQ(w.Transfer(BRepBuilderAPI_MakeEdge(gp_Pnt(0, 0, 0), gp_Pnt(10, 0, 0)).Shape(), STEPControl_AsIs), IFSelect_RetDone);
    ASSERT_EQ(w.Write((d / "edge.step").string().c_str()), IFSelect_RetDone);
  }
  fails("{type: mesh, file: edge.step}", 4, "edge.step", {"CAD file 'edge.step'", "no solid or surface"});
  // A missing file, a wrong extension's content, keys the CAD entry does not take.
  fails("{type: mesh, file: nope.step}", 4, "nope.step", {"CAD file 'nope.step'", "no such CAD file"});
  write(d / "mesh.iges", "solid t\nendsolid t\n");
  fails("{type: mesh, file: mesh.iges}", 4, "mesh.iges", {"not an IGES file"});
  fails("{type: mesh, file: product.step, vertices: []}", 4, "vertices", {"vertices"});
  fails("{type: mesh, file: product.step, deflection: 0}", 4, "0}", {"deflection"});
  fails("{type: mesh, file: product.step, angular_deflection: 200 deg}", 4, "200 deg", {"angular_deflection", "outside the range"});
  fails("{type: mesh, file: product.step, units: furlong}", 4, "furlong", {"unknown", "furlong"});
  // Names: two entries of one file clash unless named; a name prefixes the parts.
  fails("{type: mesh, file: product.step}\n  - {type: mesh, file: product.step, parts: [bracket]}", 5, "product.step",
        {"'bracket'", "used twice"});
  write(d / "ok.yaml", "robot: {preset: arm3dof, links: [0.3, 0.25], radius: 0.01}\ntarget: [0, 0.4, 0]\n"
                       "obstacles:\n  - {type: mesh, file: product.step, parts: [screw], name: left, position: [1, 0, 0]}\n"
                       "  - {type: mesh, file: product.step, parts: [screw], name: right, position: [-1, 0, 0]}\n");
  const Scenario s = load_scenario((d / "ok.yaml").string());
  ASSERT_EQ(s.scene.obstacles.size(), 4u);
  EXPECT_EQ(s.scene.obstacles[0].name, "left/screw-1");
  EXPECT_EQ(s.scene.obstacles[3].name, "right/screw-2");
}

TEST(CadFile, LoaderErrors) {
  const fs::path d = temp_dir();
  write_step_assembly(d / "product.step", demo_parts());
  const std::string p = (d / "product.step").string();
  CadFileOptions bad;
  bad.linear_deflection = 0;
  EXPECT_THROW(load_cad_file(p, bad), InputError);
  bad = {};
  bad.angular_deflection = -1;
  EXPECT_THROW(load_cad_file(p, bad), InputError);
  EXPECT_THROW(load_cad_file(d.string() + "/x.obj"), InputError);  // not a CAD name
  EXPECT_THROW(load_cad_file(d.string() + "/"), InputError);
  // The triangle limit applies to the tessellation.
  setenv("MANIKIN_LIMIT_MESH_TRIANGLES", "50", 1);
  try {
    load_cad_file(p);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 50 triangles"), std::string::npos) << e.what();
  }
  unsetenv("MANIKIN_LIMIT_MESH_TRIANGLES");
  // The size limit.
  setenv("MANIKIN_LIMIT_CAD_BYTES", "100", 1);
  try {
    load_cad_file(p);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("MANIKIN_LIMIT_CAD_BYTES"), std::string::npos) << e.what();
  }
  unsetenv("MANIKIN_LIMIT_CAD_BYTES");
  // A part missing: the index of the name in `parts`.
  CadFileOptions missing;
  missing.parts = {"housing", "hosuing2"};
  try {
    load_cad_file(p, missing);
    ADD_FAILURE() << "no error";
  } catch (const CadPartMissing& e) {
    EXPECT_EQ(e.index(), 1u);
  }
  // Every byte of a real file cut at many places: an error or a load, never a crash.
  std::ifstream in(p, std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  int errors = 0;
  for (size_t cut = 0; cut < text.size(); cut += text.size() / 7 + 1) {
    std::string damaged = text;
    for (size_t k = cut; k < std::min(cut + 200, damaged.size()); ++k) damaged[k] = static_cast<char>('#' + (k % 40));
    write(d / "damaged.step", damaged);
    try {
      load_cad_file((d / "damaged.step").string());
    } catch (const InputError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 0);
}
