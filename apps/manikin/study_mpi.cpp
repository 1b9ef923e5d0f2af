// A design study shared across MPI ranks (study_mpi.hpp). Open MPI from Debian, through the
// module manikin-mpi.so (mpi_transport.hpp says why a module), built when CMake finds MPI and
// loaded only here; without it mpi_available() is false and the study runs threaded on one
// machine.
//
// The protocol, all on MPI_COMM_WORLD, only the main thread of each rank calling MPI
// (MPI_THREAD_FUNNELED): rank 0 opens the database (a resume checks it), lists the units not
// yet in it and broadcasts them; unit k of that list goes to rank k mod N. Each rank evaluates
// its units on its threads (the study layer's parallel_for) in a worker thread, and its main
// thread sends each finished unit's rows to rank 0 as one JSON message (tag kUnit), then a
// kDone. Rank 0's main thread commits its own units and the received ones, one transaction
// each, until every rank said kDone. A rank that fails sends kError with the message; rank 0
// then reports it and aborts the job (whatever was committed stays, and --resume goes on).
#include "study_mpi.hpp"

#include "mpi_transport.hpp"

#include "manikin/helper_file.hpp"
#include "manikin/study.hpp"

#include <dlfcn.h>

#include <chrono>
#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <iostream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

namespace manikin {

bool mpi_launched() {
  // Open MPI's mpirun; MPICH's and Slurm's PMI; srun's own count of the step's tasks.
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "SLURM_STEP_NUM_TASKS"})
    if (const char* s = std::getenv(v); s && std::atoi(s) > 1) return mpi_available();
  return false;
}

namespace {

// manikin-mpi.so beside this program (or in the build's bin folder); "" when it is not there.
std::string find_mpi_module() { return find_helper_file(kMpiModuleName, "MANIKIN_MPI_MODULE", false); }

// Joins the MPI job through the module. RTLD_GLOBAL: Open MPI's own components, which it
// loads in MPI_Init, take their symbols from libmpi and libopen-pal.
std::unique_ptr<MpiTransport> join_mpi_job() {
  const std::string path = find_mpi_module();
  if (path.empty())
    throw InputError(std::string("this manikin has no MPI: ") + kMpiModuleName +
                     " is not beside it (install libopenmpi-dev and rebuild)");
  void* module = ::dlopen(path.c_str(), RTLD_NOW | RTLD_GLOBAL);  // never closed: MPI starts once
  if (!module) throw std::runtime_error("cannot load " + path + ": " + ::dlerror());
  const auto make = reinterpret_cast<MpiTransportFactory>(::dlsym(module, kMpiTransportFactory));
  if (!make) throw std::runtime_error(path + " has no " + kMpiTransportFactory);
  return std::unique_ptr<MpiTransport>(make());
}

}  // namespace

bool mpi_available() {
  static const bool found = !find_mpi_module().empty();
  return found;
}

namespace {

constexpr int kUnit = 1, kDone = 2, kError = 3;

// A finished unit as it travels: its indices, time and rows.
std::string encode(const StudyUnitResult& f) {
  nlohmann::json rows = nlohmann::json::array();
  for (const StudyRow& r : f.rows) rows.push_back(study_row_json(r));
  return nlohmann::json{{"design", f.unit.design}, {"member", f.unit.member}, {"ms", f.elapsed_ms}, {"rows", rows}}.dump();
}

StudyUnitResult decode(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text);
  StudyUnitResult f;
  f.unit.design = j.at("design").get<int>();
  f.unit.member = j.at("member").get<int>();
  f.elapsed_ms = j.at("ms").get<double>();
  for (const auto& r : j.at("rows")) f.rows.push_back(study_row_from_json(r));
  return f;
}

// Broadcast from rank 0: a list of numbers, or (count -1) an error text.
void broadcast_list(MpiTransport& mpi, std::vector<int>& list, std::string& error) {
  int n = mpi.rank() == 0 ? (error.empty() ? static_cast<int>(list.size()) : -1) : 0;
  mpi.broadcast(&n, 1);
  if (n < 0) {
    int len = static_cast<int>(error.size());
    mpi.broadcast(&len, 1);
    error.resize(static_cast<size_t>(len));
    mpi.broadcast(error.data(), len);
    return;
  }
  list.resize(static_cast<size_t>(n));
  if (n > 0) mpi.broadcast(list.data(), n);
}

}  // namespace

MpiStudyResult run_design_study_mpi(const DesignStudy& study, const std::string& out_dir, const StudyRunOptions& options) {
  const std::unique_ptr<MpiTransport> mpi = join_mpi_job();  // MPI_Finalize when it goes
  MpiStudyResult res;
  res.rank = mpi->rank();
  res.ranks = mpi->ranks();
  const auto t0 = std::chrono::steady_clock::now();

  const std::vector<std::vector<std::string>> points = design_points(study);
  const size_t nm = study.members.size();
  std::unique_ptr<StudyDatabase> db;
  std::vector<int> pending;  // units as design * members + member, for the broadcast
  std::string error;
  if (res.rank == 0) {
    try {
      db = std::make_unique<StudyDatabase>(study, out_dir, options.resume);
      res.summary.database = db->path();
      res.summary.units = points.size() * nm;
      for (const StudyUnit& u : db->pending_units(points.size(), nm))
        pending.push_back(u.design * static_cast<int>(nm) + u.member);
      res.summary.already_done = res.summary.units - pending.size();
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  broadcast_list(*mpi, pending, error);
  if (!error.empty()) {
    if (res.rank == 0) throw InputError(error);
    return res;  // rank 0 reports it
  }

  // This rank's share, evaluated in a worker thread; the main thread talks MPI.
  std::vector<StudyUnit> mine;
  for (size_t k = static_cast<size_t>(res.rank); k < pending.size(); k += static_cast<size_t>(res.ranks))
    mine.push_back({pending[k] / static_cast<int>(nm), pending[k] % static_cast<int>(nm)});
  std::mutex mu;
  std::condition_variable cv;
  std::deque<StudyUnitResult> ready;
  bool worker_done = false;
  std::string worker_error;
  std::thread worker([&] {
    try {
      const std::vector<Scenario> scenarios = design_scenarios(study, points, mine);
      parallel_for(
          mine.size(),
          [&](size_t k) {
            const size_t d = static_cast<size_t>(mine[k].design);
            StudyUnitResult f = run_study_unit(study, scenarios[d], points[d], mine[k]);
            std::lock_guard<std::mutex> lock(mu);
            ready.push_back(std::move(f));
            cv.notify_all();
          },
          options.threads);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mu);
      worker_error = e.what();
    }
    std::lock_guard<std::mutex> lock(mu);
    worker_done = true;
    cv.notify_all();
  });
  struct Join {
    std::thread& t;
    ~Join() {
      if (t.joinable()) t.join();
    }
  } join{worker};

  // Takes the next finished unit of this rank (waiting up to `wait`); false when none.
  const auto next = [&](StudyUnitResult& f, bool& finished, std::string& failed, std::chrono::milliseconds wait) {
    std::unique_lock<std::mutex> lock(mu);
    cv.wait_for(lock, wait, [&] { return !ready.empty() || worker_done; });
    finished = worker_done && ready.empty();
    failed = worker_error;
    if (ready.empty()) return false;
    f = std::move(ready.front());
    ready.pop_front();
    return true;
  };

  if (res.rank != 0) {
    for (;;) {
      StudyUnitResult f;
      bool finished = false;
      std::string failed;
      if (next(f, finished, failed, std::chrono::milliseconds(200))) mpi->send_to_root(encode(f), kUnit);
      if (!failed.empty()) {
        mpi->send_to_root("rank " + std::to_string(res.rank) + ": " + failed, kError);
        break;
      }
      if (finished) {
        mpi->send_to_root("", kDone);
        break;
      }
    }
    worker.join();
    mpi->barrier();
    return res;
  }

  // Rank 0: commit its own units and the others' until every rank is done.
  size_t committed = res.summary.already_done;
  const auto commit = [&](const StudyUnitResult& f) {
    db->commit(f, points.at(static_cast<size_t>(f.unit.design)));
    ++res.summary.evaluated;
    ++committed;
    if (options.progress) options.progress(committed, res.summary.units, study_unit_outcome(study, f));
  };
  int others = res.ranks - 1;
  bool mine_finished = false;
  std::string failed;
  while (others > 0 || !mine_finished) {
    bool idle = true;
    std::string text;
    int tag = 0;
    if (mpi->poll(text, tag)) {
      idle = false;
      if (tag == kUnit) commit(decode(text));
      else if (tag == kDone) --others;
      else {
        failed = text;
        break;
      }
    }
    if (!mine_finished) {
      StudyUnitResult f;
      std::string local_failed;
      if (next(f, mine_finished, local_failed, std::chrono::milliseconds(idle ? 2 : 0))) commit(f);
      if (!local_failed.empty()) {
        failed = "rank 0: " + local_failed;
        break;
      }
    } else if (idle) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  if (!failed.empty()) {
    std::cerr << "manikin study: " << failed << " (the units committed so far stay; --resume goes on)\n";
    mpi->abort(2);
  }
  worker.join();
  mpi->barrier();
  res.summary.elapsed_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace manikin
