// The MPI calls of a study shared across ranks (study_mpi.cpp), behind an interface that a
// module loaded only then implements: apps/manikin/mpi/transport.cpp, built as manikin-mpi.so
// beside the programs. Why a module: Open MPI is eight shared libraries whose loading took
// about 15 ms of every start of manikin, whatever the command (docs/performance.md), and only
// a study under mpirun calls them.
#pragma once

#include <string>

namespace manikin {

// MPI_COMM_WORLD after MPI_Init_thread(MPI_THREAD_FUNNELED): only the thread that made it may
// call it. Deleting it calls MPI_Finalize.
class MpiTransport {
 public:
  virtual ~MpiTransport() = default;
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  // The text to rank 0, with a tag.
  virtual void send_to_root(const std::string& text, int tag) = 0;
  // The next message that has arrived from any rank (MPI_Iprobe, then MPI_Recv): its text
  // and tag; false when none has.
  virtual bool poll(std::string& text, int& tag) = 0;
  // From rank 0 to every rank (MPI_Bcast).
  virtual void broadcast(int* values, int count) = 0;
  virtual void broadcast(char* bytes, int count) = 0;
  virtual void barrier() = 0;
  [[noreturn]] virtual void abort(int code) = 0;
};

// The module's one exported function: joins the job (MPI_Init_thread) and returns the
// transport, which the caller owns.
using MpiTransportFactory = MpiTransport* (*)();
inline constexpr const char* kMpiTransportFactory = "manikin_mpi_transport_v1";
inline constexpr const char* kMpiModuleName = "manikin-mpi.so";

}  // namespace manikin
