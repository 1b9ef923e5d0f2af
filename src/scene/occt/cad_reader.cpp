// manikin-cad-reader PATH OPTIONS: reads one STEP or IGES file through Open CASCADE's XDE and
// writes the parts to its standard output, in cad_wire's bytes: 'K' and the parts, 'P' and a
// missing part's index and message, or 'E' and a message. Started by load_cad_file
// (src/scene/cad_file.cpp), which has checked the file's name, size, head and tail and the
// options already; this is the only code of manikin that links Open CASCADE.
#include "manikin/cad_file.hpp"
#include "manikin/input_file.hpp"
#include "manikin/text.hpp"

#include "../cad_wire.hpp"

#include <BRepBndLib.hxx>
#include <BRepGProp.hxx>
#include <BRepMesh_IncrementalMesh.hxx>
#include <BRep_Tool.hxx>
#include <Bnd_Box.hxx>
#include <GProp_GProps.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <IGESControl_Controller.hxx>
#include <IGESCAFControl_Reader.hxx>
#include <IGESControl_Reader.hxx>
#include <IGESData_GlobalSection.hxx>
#include <IGESData_IGESModel.hxx>
#include <Interface_Check.hxx>
#include <Interface_CheckIterator.hxx>
#include <Interface_InterfaceModel.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Poly_Triangulation.hxx>
#include <Precision.hxx>
#include <Quantity_Color.hxx>
#include <STEPCAFControl_Controller.hxx>
#include <STEPCAFControl_Reader.hxx>
#include <STEPConstruct_UnitContext.hxx>
#include <STEPControl_Reader.hxx>
#include <Standard_Failure.hxx>
#include <StepData_GlobalFactors.hxx>
#include <StepData_StepModel.hxx>
#include <StepGeom_GeomRepContextAndGlobUnitAssCtxAndGlobUncertaintyAssCtx.hxx>
#include <StepGeom_GeometricRepresentationContextAndGlobalUnitAssignedContext.hxx>
#include <StepRepr_GlobalUnitAssignedContext.hxx>
#include <TCollection_AsciiString.hxx>
#include <TDF_Label.hxx>
#include <TDF_LabelSequence.hxx>
#include <TDataStd_Name.hxx>
#include <TDocStd_Document.hxx>
#include <TopExp_Explorer.hxx>
#include <TopLoc_Location.hxx>
#include <TopoDS.hxx>
#include <TopoDS_Face.hxx>
#include <TopoDS_Shape.hxx>
#include <UnitsMethods.hxx>
#include <XCAFApp_Application.hxx>
#include <XCAFDoc_ColorTool.hxx>
#include <XCAFDoc_DocumentTool.hxx>
#include <XCAFDoc_ShapeTool.hxx>
#include <XSControl_WorkSession.hxx>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <mutex>
#include <stdexcept>
#include <unordered_map>

#include <unistd.h>

#include <cerrno>
#include <cstdint>

namespace manikin {
namespace {

using namespace cad_wire;

// Open CASCADE reports to its default messenger, which prints to the standard output; a
// library must not (the CLI's stdout carries results). Removed once, for the process.
void silence_occt() {
  static std::once_flag once;
  std::call_once(once, [] {
    const Handle(Message_Messenger)& m = Message::DefaultMessenger();
    Message_SequenceOfPrinters& printers = m->ChangePrinters();
    printers.Clear();
  });
}

std::string label_name(const TDF_Label& l) {
  Handle(TDataStd_Name) n;
  if (!l.FindAttribute(TDataStd_Name::GetID(), n)) return "";
  const TCollection_AsciiString utf8(n->Get());  // UTF-8
  std::string s(utf8.ToCString());
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '_';  // names are printed
  return trim_copy(s);
}

// OCCT's own names for an instance that has none: "=>[0:1:1:2]" (the link to its product) or
// a bare number (the assembly usage's id). Such an instance is called by its product's name.
bool meaningful_instance_name(const std::string& s) {
  if (s.empty() || s.rfind("=>", 0) == 0) return false;
  if (std::all_of(s.begin(), s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; })) return false;
  if (s.size() > 4 && s.rfind("NAUO", 0) == 0 &&
      std::all_of(s.begin() + 4, s.end(), [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }))
    return false;
  return true;
}

struct Found {
  TDF_Label label;       // the part's (product's) label
  TopLoc_Location loc;   // where the assembly places it
  std::string name;      // before making names unique
  std::string path;
  std::optional<std::array<double, 3>> instance_color;
};

std::optional<std::array<double, 3>> label_color(const Handle(XCAFDoc_ColorTool)& colors, const TDF_Label& l) {
  Quantity_Color c;
  if (colors->GetColor(l, XCAFDoc_ColorSurf, c) || colors->GetColor(l, XCAFDoc_ColorGen, c)) {
    // The file's sRGB values (Quantity_TOC_sRGB): what the CAD tool shows.
    Standard_Real r = 0, g = 0, b = 0;
    c.Values(r, g, b, Quantity_TOC_sRGB);
    return std::array<double, 3>{r, g, b};
  }
  return std::nullopt;
}

void collect(const Handle(XCAFDoc_ShapeTool)& shapes, const Handle(XCAFDoc_ColorTool)& colors, const TDF_Label& label,
             const TopLoc_Location& loc, const std::string& name, const std::string& path,
             std::optional<std::array<double, 3>> color, int depth, std::vector<Found>& out) {
  if (depth > 64) throw InputError("", 0, 0, "the assembly tree is deeper than 64 levels at '" + path + "'");
  if (shapes->IsAssembly(label)) {
    TDF_LabelSequence components;
    shapes->GetComponents(label, components, false);
    for (Standard_Integer i = 1; i <= components.Length(); ++i) {
      const TDF_Label& c = components.Value(i);
      TDF_Label ref;
      if (!shapes->GetReferredShape(c, ref)) continue;
      const std::string own = label_name(c);
      std::string n = meaningful_instance_name(own) ? own : label_name(ref);
      auto col = label_color(colors, c);
      if (!col) col = color;
      collect(shapes, colors, ref, loc * XCAFDoc_ShapeTool::GetLocation(c), n, path.empty() ? n : path + "/" + n, col,
              depth + 1, out);
    }
    return;
  }
  out.push_back({label, loc, name, path, color});
}

// The reader's own complaints about the entities it parsed (a damaged entity, a parameter of
// the wrong type, a reference to nothing): a file with any is refused before the transfer,
// which would follow the broken references (OCCT 7.6 dereferences a null point and crashes).
void check_parsed_model(const std::string& path, XSControl_Reader& reader, const std::string& format) {
  const Interface_CheckIterator checks = reader.WS()->ModelCheckList(false);
  if (checks.IsEmpty(true)) return;
  const Handle(Interface_InterfaceModel) model = reader.Model();
  int failed = 0;
  std::string first;
  for (checks.Start(); checks.More(); checks.Next()) {
    const Handle(Interface_Check)& c = checks.Value();
    if (c.IsNull() || !c->HasFailed()) continue;
    ++failed;
    if (!first.empty()) continue;
    const Standard_Integer num = checks.Number();
    std::string where = "the file";
    if (!model.IsNull() && num > 0 && num <= model->NbEntities()) {
      const Handle(TCollection_HAsciiString) label = model->StringLabel(model->Value(num));
      where = "entity " + (label.IsNull() ? std::to_string(num) : std::string(label->ToCString()));
    }
    first = where + ": " + printable(trim_copy(c->CFail(1)));
  }
  if (failed == 0) return;
  throw InputError(path, 0, 0, "the " + format + " file is damaged: " + std::to_string(failed) +
                                   (failed == 1 ? " entity fails" : " entities fail") + " to parse (" + first + ")");
}

// The file's declared length unit in m (0 when unknown), and its name.
std::pair<double, std::string> step_file_unit(STEPControl_Reader& reader) {
  double unit = 0.0;
  const Handle(StepData_StepModel) model = reader.StepModel();
  if (!model.IsNull()) {
    for (Standard_Integer i = 1; i <= model->NbEntities() && unit == 0.0; ++i) {
      const Handle(Standard_Transient) e = model->Value(i);
      Handle(StepRepr_GlobalUnitAssignedContext) units;
      if (auto a = Handle(StepGeom_GeomRepContextAndGlobUnitAssCtxAndGlobUncertaintyAssCtx)::DownCast(e); !a.IsNull())
        units = a->GlobalUnitAssignedContext();
      else if (auto b = Handle(StepGeom_GeometricRepresentationContextAndGlobalUnitAssignedContext)::DownCast(e); !b.IsNull())
        units = b->GlobalUnitAssignedContext();
      if (units.IsNull()) continue;
      STEPConstruct_UnitContext uc;
      if (uc.ComputeFactors(units) == 0 && uc.LengthDone())
        // LengthFactor: the file's unit in the STEP translator's current unit, CascadeUnit (mm;
        // a transfer into a document in m changes it for the process, hence read, not assumed).
        unit = uc.LengthFactor() * StepData_GlobalFactors::Intance().CascadeUnit() * 1e-3;
    }
  }
  TColStd_SequenceOfAsciiString lengths, angles, solid_angles;
  reader.FileUnits(lengths, angles, solid_angles);
  std::string name = lengths.IsEmpty() ? "" : std::string(lengths.First().ToCString());
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (name == "millimetre") name = "mm";
  else if (name == "metre") name = "m";
  else if (name == "centimetre") name = "cm";
  else if (name == "inch") name = "in";
  return {unit, name};
}

std::pair<double, std::string> iges_file_unit(IGESControl_Reader& reader) {
  const Handle(IGESData_IGESModel) model = reader.IGESModel();
  if (model.IsNull()) return {0.0, ""};
  const IGESData_GlobalSection& g = model->GlobalSection();
  const int flag = g.UnitFlag();
  if (flag < 1 || flag > 11) return {0.0, ""};
  // GetLengthFactorValue: the unit in mm.
  const double unit = UnitsMethods::GetLengthFactorValue(flag) * 1e-3;
  std::string name = g.UnitName().IsNull() ? "" : std::string(g.UnitName()->ToCString());
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (name == "in" || name == "inch") name = "in";
  return {unit, name};
}

// Vertices merged by their exact coordinates: the faces of a solid share their edges' points.
struct PointKey {
  double x, y, z;
  bool operator==(const PointKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PointHash {
  size_t operator()(const PointKey& p) const {
    const std::hash<double> h;
    return h(p.x) ^ (h(p.y) * 0x9e3779b97f4a7c15ULL) ^ (h(p.z) * 0xc2b2ae3d27d4eb4fULL);
  }
};

// The file through Open CASCADE (in the reader's own process: run_isolated).
CadFile read_with_occt(const std::string& path, const CadFileOptions& options) {
  const bool step = is_step_extension(lower_extension(path));
  silence_occt();

  CadFile out;
  out.format = step ? "STEP" : "IGES";
  Handle(TDocStd_Document) doc;
  XCAFApp_Application::GetApplication()->NewDocument("MDTV-XCAF", doc);
  // The document's length unit, set before the transfer: the readers convert the file's own
  // unit into it (OCCT's session unit, mm, otherwise).
  XCAFDoc_DocumentTool::SetLengthUnit(doc, 1.0);
  struct Closer {
    Handle(TDocStd_Document)& d;
    ~Closer() {
      if (!d.IsNull() && d->CanClose() == CDM_CCS_OK) d->Close();
    }
  } closer{doc};

  if (step) {
    STEPCAFControl_Reader reader;
    reader.SetColorMode(true);
    reader.SetNameMode(true);
    reader.SetLayerMode(false);
    reader.SetPropsMode(false);
    reader.SetGDTMode(false);
    reader.SetMatMode(false);
    reader.SetViewMode(false);
    if (reader.ReadFile(path.c_str()) != IFSelect_RetDone)
      throw InputError(path, 0, 0, "Open CASCADE cannot parse the STEP file (a syntax error in its entities)");
    check_parsed_model(path, reader.ChangeReader(), "STEP");
    if (reader.NbRootsForTransfer() == 0) throw InputError(path, 0, 0, "the STEP file holds no product or shape to read");
    std::tie(out.file_unit, out.file_unit_name) = step_file_unit(reader.ChangeReader());
    if (!reader.Transfer(doc)) throw InputError(path, 0, 0, "Open CASCADE cannot translate the STEP file's shapes");
  } else {
    IGESCAFControl_Reader reader;
    reader.SetColorMode(true);
    reader.SetNameMode(true);
    reader.SetLayerMode(false);
    if (reader.ReadFile(path.c_str()) != IFSelect_RetDone)
      throw InputError(path, 0, 0, "Open CASCADE cannot parse the IGES file");
    check_parsed_model(path, reader, "IGES");
    std::tie(out.file_unit, out.file_unit_name) = iges_file_unit(reader);
    if (reader.NbRootsForTransfer() == 0) throw InputError(path, 0, 0, "the IGES file holds no entity to translate");
    if (!reader.Transfer(doc)) throw InputError(path, 0, 0, "Open CASCADE cannot translate the IGES file's entities");
  }
  // What the document's unit is after the transfer (m per document unit): read back, not
  // assumed.
  double doc_unit = 1.0;
  if (!XCAFDoc_DocumentTool::GetLengthUnit(doc, doc_unit) || !(doc_unit > 0.0)) doc_unit = 1.0;

  double factor = options.scale;  // scene m per document unit, before `doc_unit`
  if (options.unit) {
    if (!(out.file_unit > 0.0))
      throw InputError(path, 0, 0, "the file declares no length unit that Open CASCADE reads, so 'units' cannot replace it");
    factor *= *options.unit / out.file_unit;
  }
  factor *= doc_unit;

  const Handle(XCAFDoc_ShapeTool) shapes = XCAFDoc_DocumentTool::ShapeTool(doc->Main());
  const Handle(XCAFDoc_ColorTool) colors = XCAFDoc_DocumentTool::ColorTool(doc->Main());
  TDF_LabelSequence roots;
  shapes->GetFreeShapes(roots);
  std::vector<Found> found;
  for (Standard_Integer i = 1; i <= roots.Length(); ++i) {
    const TDF_Label& r = roots.Value(i);
    const std::string n = label_name(r);
    if (shapes->IsAssembly(r)) {
      collect(shapes, colors, r, XCAFDoc_ShapeTool::GetShape(r).Location(), n, n, label_color(colors, r), 0, found);
      // The assembly's own location is in its shape; its parts' are relative to it.
    } else {
      found.push_back({r, TopLoc_Location(), n, n, std::nullopt});
    }
  }
  // Parts without geometry to draw (points, curves, empty products) are left out.
  std::vector<Found> parts;
  for (Found& f : found) {
    const TopoDS_Shape s = XCAFDoc_ShapeTool::GetShape(f.label);
    if (s.IsNull()) continue;
    TopExp_Explorer faces(s, TopAbs_FACE);
    if (!faces.More()) continue;
    parts.push_back(std::move(f));
  }
  if (parts.empty())
    throw InputError(path, 0, 0, std::string("the ") + out.format +
                                     " file holds no solid or surface (no face to tessellate: only points, curves or nothing)");

  // Names: the tree's, "part<k>" for an unnamed one; repeated names numbered "-1", "-2", ...
  std::map<std::string, int> count;
  for (size_t k = 0; k < parts.size(); ++k) {
    if (parts[k].name.empty()) parts[k].name = "part" + std::to_string(k + 1);
    ++count[parts[k].name];
  }
  std::vector<std::string> names(parts.size()), bases(parts.size());
  {
    std::map<std::string, int> seen;
    std::vector<std::string> taken;
    for (size_t k = 0; k < parts.size(); ++k) {
      bases[k] = parts[k].name;
      if (count[bases[k]] == 1) names[k] = bases[k];
    }
    for (size_t k = 0; k < parts.size(); ++k) {
      if (!names[k].empty()) continue;
      std::string n;
      do n = bases[k] + "-" + std::to_string(++seen[bases[k]]);
      while (std::find(names.begin(), names.end(), n) != names.end());
      names[k] = n;
    }
  }
  out.all_parts = names;

  // The parts asked for: a unique name, or the name copies share.
  std::vector<bool> keep(parts.size(), options.parts.empty());
  for (size_t w = 0; w < options.parts.size(); ++w) {
    const std::string& want = options.parts[w];
    bool any = false;
    for (size_t k = 0; k < parts.size(); ++k)
      if (names[k] == want || bases[k] == want) keep[k] = any = true;
    if (!any) {
      std::vector<std::string> known = names;
      for (const std::string& b : bases)
        if (std::find(known.begin(), known.end(), b) == known.end()) known.push_back(b);
      throw CadPartMissing(path, "the file has no part named '" + shorten(want) + "'" + suggestion(want, known), w);
    }
  }

  const std::uintmax_t max_triangles = input_limit("MESH_TRIANGLES", kMaxMeshTriangles);
  std::uintmax_t total = 0;
  const double deflection = options.linear_deflection / factor;  // in the document's unit
  if (!(deflection > Precision::Confusion()))
    throw InputError(path, 0, 0, "the deflection is finer than Open CASCADE's precision (" +
                                     std::to_string(Precision::Confusion() * factor * 1e3) +
                                     " mm at this unit and scale)");
  for (size_t k = 0; k < parts.size(); ++k) {
    if (!keep[k]) continue;
    const Found& f = parts[k];
    const TopoDS_Shape shape = XCAFDoc_ShapeTool::GetShape(f.label);
    // One thread: the parts come out the same on every machine, and a file is read in tens of
    // milliseconds.
    BRepMesh_IncrementalMesh mesher(shape, deflection, false, options.angular_deflection, false);
    if (!mesher.IsDone()) throw InputError(path, 0, 0, "Open CASCADE cannot tessellate part '" + names[k] + "'");

    const gp_Trsf place = f.loc.Transformation();
    std::vector<Vec3> vertices;
    std::vector<std::array<int, 3>> triangles;
    std::unordered_map<PointKey, int, PointHash> index;
    std::map<std::array<double, 3>, double> face_color_area;
    for (TopExp_Explorer ex(shape, TopAbs_FACE); ex.More(); ex.Next()) {
      const TopoDS_Face& face = TopoDS::Face(ex.Current());
      TopLoc_Location face_loc;
      const Handle(Poly_Triangulation) tri = BRep_Tool::Triangulation(face, face_loc);
      if (tri.IsNull()) continue;  // a face BRepMesh could not mesh (degenerate): nothing to collide
      total += static_cast<std::uintmax_t>(tri->NbTriangles());
      if (total > max_triangles)
        throw InputError(path, 0, 0, "the tessellation has more than " + std::to_string(max_triangles) +
                                         " triangles (the limit; raise the deflection, or set MANIKIN_LIMIT_MESH_TRIANGLES)");
      const gp_Trsf t = place * face_loc.Transformation();
      std::vector<int> map(static_cast<size_t>(tri->NbNodes()) + 1, -1);
      for (Standard_Integer n = 1; n <= tri->NbNodes(); ++n) {
        const gp_Pnt p = tri->Node(n).Transformed(t);
        const Vec3 x = factor * Vec3(p.X(), p.Y(), p.Z());
        const Vec3 w = options.pose * x;
        if (!w.allFinite()) throw InputError(path, 0, 0, "part '" + names[k] + "' has a non-finite point");
        if (w.cwiseAbs().maxCoeff() > kMaxCadExtent)
          throw InputError(path, 0, 0, "part '" + names[k] + "' has a point " + std::to_string(w.cwiseAbs().maxCoeff()) +
                                           " m from the scene's origin, beyond " +
                                           std::to_string(static_cast<int>(kMaxCadExtent)) + " m (are the units right?)");
        const auto [it, added] = index.try_emplace(PointKey{x.x(), x.y(), x.z()}, static_cast<int>(vertices.size()));
        if (added) vertices.push_back(x);
        map[static_cast<size_t>(n)] = it->second;
      }
      const bool reversed = face.Orientation() == TopAbs_REVERSED;
      double area = 0.0;
      for (Standard_Integer j = 1; j <= tri->NbTriangles(); ++j) {
        Standard_Integer a = 0, b = 0, c = 0;
        tri->Triangle(j).Get(a, b, c);
        if (reversed) std::swap(b, c);
        const std::array<int, 3> idx{map[static_cast<size_t>(a)], map[static_cast<size_t>(b)], map[static_cast<size_t>(c)]};
        if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) continue;  // collapsed by the merge
        triangles.push_back(idx);
        const Vec3& p0 = vertices[static_cast<size_t>(idx[0])];
        area += 0.5 * (vertices[static_cast<size_t>(idx[1])] - p0).cross(vertices[static_cast<size_t>(idx[2])] - p0).norm();
      }
      Quantity_Color c;
      if (colors->GetColor(face, XCAFDoc_ColorSurf, c) || colors->GetColor(face, XCAFDoc_ColorGen, c)) {
        Standard_Real r = 0, g = 0, b = 0;
        c.Values(r, g, b, Quantity_TOC_sRGB);
        face_color_area[{r, g, b}] += area;
      }
    }
    if (triangles.empty()) throw InputError(path, 0, 0, "part '" + names[k] + "' has no triangles after tessellation");

    CadPart part;
    part.path = f.path.empty() ? names[k] : f.path;
    part.triangles = triangles.size();
    GProp_GProps props;
    BRepGProp::VolumeProperties(shape, props);
    part.exact_volume = std::abs(props.Mass()) * factor * factor * factor;
    part.obstacle = make_mesh(names[k], std::move(vertices), std::move(triangles), options.pose);
    // The colour: the instance's, else the part's, else the one covering most of its faces.
    part.obstacle.color = f.instance_color ? f.instance_color : label_color(colors, f.label);
    if (!part.obstacle.color && !face_color_area.empty()) {
      const auto best = std::max_element(face_color_area.begin(), face_color_area.end(),
                                         [](const auto& a, const auto& b) { return a.second < b.second; });
      part.obstacle.color = best->first;
    }
    out.parts.push_back(std::move(part));
  }
  return out;
}

// Open CASCADE's exceptions as InputErrors naming the file.
CadFile read_guarded(const std::string& path, const CadFileOptions& options) {
  try {
    return read_with_occt(path, options);
  } catch (const CadPartMissing&) {
    throw;
  } catch (const InputError& e) {
    if (e.file().empty()) throw InputError(path, 0, 0, e.message());
    throw;
  } catch (const Standard_Failure& e) {
    const char* why = e.GetMessageString();
    throw InputError(path, 0, 0, std::string("Open CASCADE failed on the file: ") + e.DynamicType()->Name() +
                                     (why && *why ? std::string(": ") + why : std::string()));
  } catch (const std::bad_alloc&) {
    throw InputError(path, 0, 0, "Open CASCADE ran out of memory on the file");
  }
}

bool write_all(int fd, const std::string& b) {
  size_t at = 0;
  while (at < b.size()) {
    const ssize_t n = ::write(fd, b.data() + at, b.size() - at);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    at += static_cast<size_t>(n);
  }
  return true;
}

// OCCT's translators register themselves on first use (controllers, static parameters, the
// XCAF application: some 25 ms), before the reading.
void prepare_occt() {
  static std::once_flag once;
  std::call_once(once, [] {
    silence_occt();
    STEPCAFControl_Controller::Init();
    IGESControl_Controller::Init();
    XCAFApp_Application::GetApplication();
    // A reader of each kind made once: their work sessions load the protocols and the
    // translators' static parameters.
    STEPCAFControl_Reader step;
    IGESCAFControl_Reader iges;
  });
}

}  // namespace
}  // namespace manikin

int main(int argc, char** argv) {
  using namespace manikin;
  using namespace manikin::cad_wire;
  if (argc != 3) {
    std::fputs("usage: manikin-cad-reader FILE OPTIONS (started by manikin's CAD loader, not by hand)\n", stderr);
    return 2;
  }
  const std::string path = argv[1];
  std::string answer;
  try {
    const CadFileOptions options = decode_options(argv[2]);
    prepare_occt();
    answer = "K" + serialize(read_guarded(path, options));
  } catch (const CadPartMissing& e) {
    answer = "P";
    put_u64(answer, e.index());
    put_str(answer, e.message());
  } catch (const InputError& e) {
    answer = "E";
    put_str(answer, e.message());
  } catch (const std::exception& e) {
    answer = "E";
    put_str(answer, std::string("the CAD reader failed: ") + e.what());
  } catch (...) {
    answer = "E";
    put_str(answer, "the CAD reader failed with an unknown exception");
  }
  // _exit: no destructors of OCCT's static state, and (under the sanitizers) no leak check of
  // what OCCT keeps until the end; the answer is written already.
  ::_exit(write_all(STDOUT_FILENO, answer) ? 0 : 1);
}
