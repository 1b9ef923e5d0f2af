// manikin-mpi.so: the MpiTransport of apps/manikin/mpi_transport.hpp over Open MPI. The only
// file that includes mpi.h; `manikin study` loads it (dlopen) when an MPI launcher started it.
#include "../mpi_transport.hpp"

#include <mpi.h>

#include <cstdlib>

namespace {

class OpenMpiTransport final : public manikin::MpiTransport {
 public:
  OpenMpiTransport() {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
  }
  ~OpenMpiTransport() override { MPI_Finalize(); }

  int rank() const override { return rank_; }
  int ranks() const override { return ranks_; }

  void send_to_root(const std::string& text, int tag) override {
    MPI_Send(text.data(), static_cast<int>(text.size()), MPI_CHAR, 0, tag, MPI_COMM_WORLD);
  }

  bool poll(std::string& text, int& tag) override {
    int flag = 0;
    MPI_Status st;
    MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
    if (!flag) return false;
    int n = 0;
    MPI_Get_count(&st, MPI_CHAR, &n);
    text.assign(static_cast<size_t>(n), '\0');
    MPI_Recv(text.data(), n, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    tag = st.MPI_TAG;
    return true;
  }

  void broadcast(int* values, int count) override { MPI_Bcast(values, count, MPI_INT, 0, MPI_COMM_WORLD); }
  void broadcast(char* bytes, int count) override { MPI_Bcast(bytes, count, MPI_CHAR, 0, MPI_COMM_WORLD); }
  void barrier() override { MPI_Barrier(MPI_COMM_WORLD); }
  [[noreturn]] void abort(int code) override {
    MPI_Abort(MPI_COMM_WORLD, code);
    std::abort();  // MPI_Abort does not return in Open MPI
  }

 private:
  int rank_ = 0, ranks_ = 1;
};

}  // namespace

extern "C" __attribute__((visibility("default"))) manikin::MpiTransport* manikin_mpi_transport_v1() {
  return new OpenMpiTransport();
}
