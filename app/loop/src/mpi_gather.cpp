#include "vbc/app/loop/mpi_gather.hpp"

#include <stdexcept>

#ifdef VBC_WITH_MPI
#include <mpi.h>
#endif

namespace vbc::app {

#ifdef VBC_WITH_MPI

bool mpi_available() { return true; }

namespace {

void check(int code, const char* call) {
  if (code == MPI_SUCCESS) return;
  char message[MPI_MAX_ERROR_STRING];
  int length = 0;
  MPI_Error_string(code, message, &length);
  throw std::runtime_error(std::string(call) + " failed: " + std::string(message, std::size_t(length)));
}

// MPI_Init on construction, MPI_Finalize on every way out.
struct MpiScope {
  MpiScope() {
    int initialised = 0;
    MPI_Initialized(&initialised);
    if (!initialised) check(MPI_Init(nullptr, nullptr), "MPI_Init");
    MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  }
  ~MpiScope() { MPI_Finalize(); }
};

}  // namespace

std::optional<std::vector<std::string>> mpi_gather_at_root(const std::string& text) {
  MpiScope scope;
  int rank = 0, size = 1;
  check(MPI_Comm_rank(MPI_COMM_WORLD, &rank), "MPI_Comm_rank");
  check(MPI_Comm_size(MPI_COMM_WORLD, &size), "MPI_Comm_size");
  if (text.size() > std::size_t(1) << 30) throw std::runtime_error("mpi gather: a part over 1 GiB");
  int mine = static_cast<int>(text.size());
  std::vector<int> sizes(rank == 0 ? std::size_t(size) : 0);
  check(MPI_Gather(&mine, 1, MPI_INT, sizes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Gather");
  std::vector<int> offsets(sizes.size());
  long total = 0;
  for (std::size_t r = 0; r < sizes.size(); ++r) {
    offsets[r] = static_cast<int>(total);
    total += sizes[r];
  }
  if (total > 0x7fffffffL) throw std::runtime_error("mpi gather: the parts exceed 2 GiB");
  std::string all(rank == 0 ? std::size_t(total) : 0, '\0');
  check(MPI_Gatherv(text.data(), mine, MPI_CHAR, all.data(), sizes.data(), offsets.data(), MPI_CHAR, 0,
                    MPI_COMM_WORLD),
        "MPI_Gatherv");
  if (rank != 0) return std::nullopt;
  std::vector<std::string> parts;
  for (std::size_t r = 0; r < sizes.size(); ++r) parts.push_back(all.substr(std::size_t(offsets[r]), std::size_t(sizes[r])));
  return parts;
}

#else

bool mpi_available() { return false; }

std::optional<std::vector<std::string>> mpi_gather_at_root(const std::string&) {
  throw std::runtime_error(
      "this vbc was built without MPI (install libopenmpi-dev and rebuild: scripts/setup.sh); "
      "give --shard i/N and merge the reports with `vbc sim merge`");
}

#endif

}  // namespace vbc::app
