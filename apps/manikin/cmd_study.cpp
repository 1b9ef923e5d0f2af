// manikin study FILE [--threads N] [--out DIR] [--resume] [--compare A,B] [--pictures K]
//
// A design study (docs/study.md, docs/study-format.md): every member x design point of the
// study file evaluated in parallel into DIR/study.sqlite (one transaction per member x design,
// so a killed study resumes with --resume, losing and repeating nothing), then the rows
// exported to DIR/results.csv and DIR/results.json and the study report DIR/report.html with
// the worst cases' pictures. Under `mpirun -n N` the units are shared across the ranks
// (study_mpi.hpp) and rank 0 writes everything. Progress and the time left on stderr.
#include "commands.hpp"
#include "progress.hpp"
#include "study_mpi.hpp"

#include "manikin/result.hpp"
#include "manikin/study_report.hpp"
#ifdef MANIKIN_OPTIMISE
#include "manikin/study_optimise.hpp"
#endif

#include <filesystem>
#include <iostream>
#include <sstream>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include <unistd.h>

using namespace manikin;

namespace {

struct StudyArgs {
  std::string file, out, compare;
  int threads = 0;
  int pictures = 3;
  bool resume = false, optimise = false;
};

// "3,7" -> designs 3 and 7.
std::pair<int, int> compare_pair(const std::string& text, size_t designs) {
  if (text.empty()) return {-1, -1};
  const size_t comma = text.find(',');
  int a = -1, b = -1;
  try {
    if (comma == std::string::npos) throw std::invalid_argument("no comma");
    size_t used = 0;
    a = std::stoi(text.substr(0, comma), &used);
    if (used != comma) throw std::invalid_argument("junk");
    b = std::stoi(text.substr(comma + 1), &used);
    if (used != text.size() - comma - 1) throw std::invalid_argument("junk");
  } catch (const std::exception&) {
    throw InputError("--compare '" + text + "': expected two design numbers, A,B (as the report's first column shows)");
  }
  if (a < 0 || b < 0 || static_cast<size_t>(a) >= designs || static_cast<size_t>(b) >= designs)
    throw InputError("--compare '" + text + "': the study has designs 0 to " + std::to_string(designs - 1));
  return {a, b};
}

// The exports and the report, from the database (what is in it is what is reported).
void write_outputs(const DesignStudy& study, const std::string& out, const StudyRunSummary& sum, const StudyArgs& a) {
  const std::vector<StudyRow> rows = read_study_rows(sum.database);
  const std::vector<std::vector<std::string>> points = design_points(study);
  write_file_atomic((std::filesystem::path(out) / "results.csv").string(), study_rows_csv(rows));
  write_file_atomic((std::filesystem::path(out) / "results.json").string(), study_rows_json(study, rows).dump(1) + "\n");

  StudyReportInput in;
  in.study = &study;
  in.points = points;
  in.rows = rows;
  in.elapsed_s = sum.elapsed_ms / 1000.0;
  std::tie(in.compare_a, in.compare_b) = compare_pair(a.compare, points.size());
  in.pictures = worst_case_pictures(study, points, rows, static_cast<size_t>(a.pictures));
  write_file_atomic((std::filesystem::path(out) / "report.html").string(), study_report_html(in));

  size_t reached = 0;
  for (const StudyRow& r : rows) reached += r.reached;
  const std::vector<DesignSummary> designs = summarise_designs(study, points, rows);
  const DesignSummary* best = nullptr;
  for (const DesignSummary& d : designs)
    if (!best || design_better(d, *best)) best = &d;
  std::cout << study.name << ": " << sum.units << " members x designs (" << study.members.size() << " members, "
            << points.size() << " design points), " << sum.evaluated << " evaluated now"
            << (sum.already_done ? ", " + std::to_string(sum.already_done) + " already in the database" : std::string())
            << ", in " << sum.elapsed_ms / 1000.0 << " s; " << reached << " of " << rows.size()
            << " member-task rows reached\n";
  if (best)
    std::cout << "best design: " << best->design << (best->values.empty() ? "" : " (" + best->values + ")") << ", "
              << best->members_acceptable << " of " << best->members << " members acceptable, " << best->members_reaching
              << " reach\n";
  std::cout << "-> " << out << "/report.html (and study.sqlite, results.csv, results.json)\n";
}

// What --optimise refuses, in both programs (before manikin hands the run over).
void check_optimise(const DesignStudy& study, const StudyArgs& a) {
  if (!study.optimise.given) throw InputError(study.file, 0, 0, "--optimise: the study has no 'optimise:' section (docs/study-format.md)");
  if (a.resume) throw InputError("--optimise cannot --resume: an optimisation starts again (its designs depend on every earlier one)");
  if (mpi_launched()) throw InputError("--optimise runs on one machine (its members in parallel); run the grid under mpirun");
}

#ifndef MANIKIN_OPTIMISE
// manikin itself does not link NSGA-II (pagmo, 50 ms at every start): --optimise runs the
// program manikin-optimise beside it, with the same command line, in this process's place.
int run_optimise(const DesignStudy& study, const StudyArgs& a) {
  check_optimise(study, a);
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::string helper = (ec ? std::filesystem::path() : self.parent_path()) / "manikin-optimise";
  std::vector<std::string> args = command_line();
  if (args.empty()) args.push_back("manikin");
  args[0] = helper;
  std::vector<char*> argv;
  for (std::string& s : args) argv.push_back(s.data());
  argv.push_back(nullptr);
  std::cout.flush();
  std::cerr.flush();
  ::execv(helper.c_str(), argv.data());
  throw InputError("--optimise needs the program manikin-optimise beside manikin (" + helper + "): " + std::strerror(errno));
}
#else
// --optimise: NSGA-II, the front as CSV and JSON, the report on the front's designs.
int run_optimise(const DesignStudy& study, const StudyArgs& a) {
  check_optimise(study, a);
  const std::string out = a.out.empty() ? (std::filesystem::path("out") / (study.name + "-pareto")).string() : a.out;
  ProgressLine progress(study.name + " NSGA-II:");
  OptimiseOptions o;
  o.threads = a.threads;
  o.progress = [&](size_t done, size_t total, const std::string& what) { progress.update(done, std::max(done, total), what); };
  const OptimiseResult r = optimise_design_study(study, out, o);
  progress.finish();
  write_file_atomic((std::filesystem::path(out) / "pareto.csv").string(), pareto_csv(study, r.front));
  write_file_atomic((std::filesystem::path(out) / "pareto.json").string(), pareto_json(study, r).dump(1) + "\n");

  // The report on the front's designs.
  std::vector<StudyRow> rows;
  for (const StudyRow& row : read_study_rows(r.database))
    for (const ParetoPoint& p : r.front)
      if (p.design == row.design) rows.push_back(row);
  write_file_atomic((std::filesystem::path(out) / "results.csv").string(), study_rows_csv(rows));
  StudyReportInput in;
  in.study = &study;
  in.points = r.points;
  in.rows = rows;
  in.elapsed_s = r.elapsed_ms / 1000.0;
  in.objective_names = study.optimise.objectives;
  in.front = r.front;
  std::ostringstream note;
  note << "NSGA-II (pagmo), population " << study.optimise.population << ", " << r.generations << " generations, seed "
       << study.optimise.seed << ": " << r.fitness_calls << " designs asked for, " << r.evaluated.size() << " distinct evaluated ("
       << r.unit_evaluations << " member evaluations, the front's re-evaluation included) in " << r.elapsed_ms / 1000.0
       << " s. The front: the feasible designs no other evaluated design beats in every objective, each evaluated once "
       << "more for every member; the map and the tables below show those re-evaluations only.";
  in.front_note = note.str();
  in.pictures = worst_case_pictures(study, r.points, rows, static_cast<size_t>(a.pictures));
  write_file_atomic((std::filesystem::path(out) / "report.html").string(), study_report_html(in));
  std::cout << study.name << ": NSGA-II, " << r.evaluated.size() << " designs evaluated (" << r.unit_evaluations
            << " member evaluations) in " << r.elapsed_ms / 1000.0 << " s; the front has " << r.front.size() << " designs:\n";
  for (const ParetoPoint& p : r.front) {
    std::cout << "  design " << p.found_as << " (re-evaluated as " << p.design << "):";
    for (size_t i = 0; i < p.x.size(); ++i) std::cout << " " << study.parameters[i].name << " = " << p.x[i];
    std::cout << " ->";
    for (size_t i = 0; i < p.objectives.size(); ++i) {
      std::cout << " " << study.optimise.objectives[i] << " " << p.objectives[i];
      if (i < p.reevaluated.size() && p.reevaluated[i] != p.objectives[i]) std::cout << " (re-evaluated: " << p.reevaluated[i] << ")";
    }
    std::cout << "\n";
  }
  std::cout << "-> " << out << "/report.html (and pareto.csv, pareto.json, study.sqlite)\n";
  return 0;
}

#endif

int run_study(const StudyArgs& a) {
  const DesignStudy study = load_design_study(a.file);
  if (a.optimise) return run_optimise(study, a);
  const std::string out = a.out.empty() ? (std::filesystem::path("out") / study.name).string() : a.out;
  (void)compare_pair(a.compare, design_points(study).size());  // a bad --compare fails before the work
  StudyRunOptions o;
  o.threads = a.threads;
  o.resume = a.resume;
  StudyRunSummary sum;
  if (mpi_launched()) {
    // The ranks on one machine share its cores.
    if (o.threads == 0) {
      const char* local = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE");
      const int per_node = local ? std::max(1, std::atoi(local)) : 1;
      o.threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) / per_node);
    }
    std::unique_ptr<ProgressLine> progress;
    o.progress = [&](size_t done, size_t total, const std::string& what) {
      if (!progress) progress = std::make_unique<ProgressLine>(study.name + " (MPI):");
      progress->update(done, total, what);
    };
    const MpiStudyResult r = run_design_study_mpi(study, out, o);
    if (progress) progress->finish();
    if (r.rank != 0) return 0;  // rank 0 writes the outputs
    sum = r.summary;
    std::cout << study.name << ": shared across " << r.ranks << " MPI ranks\n";
  } else {
    ProgressLine progress(study.name + ":");
    o.progress = [&](size_t done, size_t total, const std::string& what) { progress.update(done, total, what); };
    sum = run_design_study(study, out, o);
    progress.finish();
  }
  write_outputs(study, out, sum, a);
  return 0;
}

}  // namespace

Command add_study_command(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* cmd = app.add_subcommand(
      "study", "evaluate every member x design point of a study file in parallel into an SQLite database, "
               "with a report (docs/study.md); under mpirun the work is shared across the ranks");
  cmd->add_option("FILE", args->file, "study file (YAML, docs/study-format.md)")->required();
  cmd->add_option("--out", args->out, "output folder (default out/<study name>)");
  cmd->add_option("--threads", args->threads, "threads (per MPI rank; default: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--resume", args->resume, "continue the database in the output folder (after a kill, say)");
  cmd->add_option("--compare", args->compare, "two designs side by side in the report, A,B (default: the best and the worst)");
  cmd->add_flag("--optimise", args->optimise, "optimise the parameters with NSGA-II (the study file's 'optimise:') "
                                              "instead of the grid; default output out/<study name>-pareto");
  cmd->add_option("--pictures", args->pictures, "worst cases drawn in the report (default 3)")->check(CLI::Range(0, 50));
  return {cmd, [args] { return run_study(*args); }};
}
