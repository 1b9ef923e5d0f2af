// Loading and tessellating a large STEP part through Open CASCADE (cad_file.hpp): the time a
// user waits for a scene read from a CAD tool. The part is made here with Open CASCADE (a
// 600 x 400 x 10 mm plate with 12 x 8 = 96 round holes of 10 mm radius, and a torus of 100 mm
// by 20 mm: curved faces that the deflection decides), written as STEP in mm, so the benchmark
// needs no data files. Two deflections, 0.5 mm (the default) and 0.05 mm, and 100 mm: the
// coarsest mesh OCCT makes, i.e. about the cost of reading and translating the file alone.
#include "manikin/cad_file.hpp"

#include <BRepAlgoAPI_Cut.hxx>
#include <BRepPrimAPI_MakeBox.hxx>
#include <BRepPrimAPI_MakeCylinder.hxx>
#include <BRepPrimAPI_MakeTorus.hxx>
#include <BRep_Builder.hxx>
#include <Interface_Static.hxx>
#include <STEPControl_Writer.hxx>
#include <TopTools_ListOfShape.hxx>
#include <TopoDS_Compound.hxx>
#include <gp_Ax2.hxx>

#include <benchmark/benchmark.h>

#include <filesystem>

using namespace manikin;
namespace fs = std::filesystem;

namespace {

fs::path plate_file() {
  static const fs::path p = [] {
    const fs::path file = fs::temp_directory_path() / "manikin_bench_plate.step";
    const TopoDS_Shape plate = BRepPrimAPI_MakeBox(600, 400, 10).Shape();
    TopTools_ListOfShape holes;
    for (int i = 0; i < 12; ++i)
      for (int j = 0; j < 8; ++j)
        holes.Append(BRepPrimAPI_MakeCylinder(gp_Ax2(gp_Pnt(25 + 50 * i, 25 + 50 * j, -1), gp_Dir(0, 0, 1)), 10, 12).Shape());
    BRepAlgoAPI_Cut cut;
    TopTools_ListOfShape args;
    args.Append(plate);
    cut.SetArguments(args);
    cut.SetTools(holes);
    cut.Build();
    const TopoDS_Shape torus = BRepPrimAPI_MakeTorus(gp_Ax2(gp_Pnt(300, 200, 100), gp_Dir(0, 0, 1)), 100, 20).Shape();
    TopoDS_Compound both;
    BRep_Builder b;
    b.MakeCompound(both);
    b.Add(both, cut.Shape());
    b.Add(both, torus);
    Interface_Static::SetCVal("write.step.unit", "MM");
    STEPControl_Writer w;
    w.Transfer(both, STEPControl_AsIs);
    w.Write(file.string().c_str());
    return file;
  }();
  return p;
}

void BM_LoadStepPlate(benchmark::State& state) {
  const fs::path file = plate_file();
  CadFileOptions opt;
  opt.linear_deflection = static_cast<double>(state.range(0)) * 1e-6;  // um
  size_t triangles = 0, parts = 0;
  for (auto _ : state) {
    const CadFile f = load_cad_file(file.string(), opt);
    triangles = 0;
    for (const CadPart& p : f.parts) triangles += p.triangles;
    parts = f.parts.size();
    benchmark::DoNotOptimize(&f);
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["parts"] = static_cast<double>(parts);
  state.counters["deflection_mm"] = opt.linear_deflection * 1e3;
  state.counters["file_kB"] = static_cast<double>(fs::file_size(file)) / 1024.0;
}
BENCHMARK(BM_LoadStepPlate)->Arg(100000)->Arg(500)->Arg(50)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
