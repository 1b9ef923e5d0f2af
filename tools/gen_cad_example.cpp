// Writes examples/cad/housing.step (docs/cad.md): the maintenance example's housing
// (examples/maintenance/housing-male-p50-auto.yaml) as a CAD tool would export it, an STEP
// AP214 assembly in mm made with Open CASCADE: "housing" (a 350 x 500 x 500 mm box with 20 mm
// walls and a 200 x 200 mm access opening in its front wall, cut with BRepAlgoAPI_Cut),
// "bracket" (20 x 300 x 170 mm, hanging from the housing's top behind the opening) and "stand"
// (350 x 500 x 840 mm), each a product placed in the assembly by its instance's location, each
// with a colour.
//
//   gen_cad_example [OUT]   (default: examples/cad/housing.step under the source folder)
#include <BRepAlgoAPI_Cut.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <Interface_Static.hxx>
#include <Quantity_Color.hxx>
#include <STEPCAFControl_Writer.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_ColorTool.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>

#include <cstdio>
#include <string>

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : std::string(MANIKIN_SOURCE_DIR) + "/examples/cad/housing.step";
  Handle(TDocStd_Document) doc;
  XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
  XCAFDoc_DocumentTool::SetLengthUnit(doc, 0.001);  // mm
  const Handle(XCAFDoc_ShapeTool) shapes = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  const Handle(XCAFDoc_ColorTool) colors = XCAFDoc_DocumentTool::ColorTool(doc->Main());
  const TDF_Label assembly = shapes->NewShape();
  TDataStd_Name::Set(assembly, "housing-assembly");

  const auto add = [&](const char* name, const TopoDS_Shape& shape, const gp_Vec& at, double r, double g, double b) {
    const TDF_Label part = shapes->AddShape(shape, false);
    TDataStd_Name::Set(part, name);
    colors->SetColor(part, Quantity_Color(r, g, b, Quantity_TOC_sRGB), XCAFDoc_ColorSurf);
    gp_Trsf t;
    t.SetTranslation(at);
    shapes->AddComponent(assembly, part, TopLoc_Location(t));
  };
  // The housing in its own frame (its lower front right corner at the origin): x 0..350
  // (front wall 0..20), y 0..500, z 0..500 mm; the opening at y 150..350, z 170..370 mm.
  const TopoDS_Shape outer = BRepPrimAPI_MakeBox(350, 500, 500).Shape();
  const TopoDS_Shape inner = BRepPrimAPI_MakeBox(gp_Pnt(20, 20, 20), 310, 460, 460).Shape();
  const TopoDS_Shape opening = BRepPrimAPI_MakeBox(gp_Pnt(-5, 150, 170), 30, 200, 200).Shape();
  const TopoDS_Shape housing = BRepAlgoAPI_Cut(BRepAlgoAPI_Cut(outer, inner).Shape(), opening).Shape();
  // Placed at x 270, y -450, z 850 mm in the scene: x 27..62, y -45..5, z 85..135 cm.
  add("housing", housing, gp_Vec(270, -450, 850), 0.62, 0.66, 0.72);
  // The bracket: x 360..380, y -350..-50, z 1160..1330 mm (80 mm behind the front wall).
  add("bracket", BRepPrimAPI_MakeBox(20, 300, 170).Shape(), gp_Vec(360, -350, 1160), 0.85, 0.45, 0.15);
  // The stand under it: x 270..620, y -450..50, z 0..840 mm.
  add("stand", BRepPrimAPI_MakeBox(350, 500, 840).Shape(), gp_Vec(270, -450, 0), 0.35, 0.35, 0.38);
  shapes->UpdateAssemblies();

  Interface_Static::SetCVal("write.step.unit", "MM");
  Interface_Static::SetCVal("write.step.schema", "AP214IS");
  STEPCAFControl_Writer writer;
  if (!writer.Transfer(doc, STEPControl_AsIs) || writer.Write(out.c_str()) != IFSelect_RetDone) {
    std::fprintf(stderr, "cannot write %s\n", out.c_str());
    return 1;
  }
  doc->Close();
  std::printf("wrote %s\n", out.c_str());
  return 0;
}
