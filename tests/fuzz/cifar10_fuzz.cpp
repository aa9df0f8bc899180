// CIFAR-10 binary batches through vbc::policy::read_cifar10 (vbc train --format cifar10), test
// part: the folder holds test_batch.bin and, optionally, batches.meta.txt.
//
// A real batch is exactly 10000 records of 3073 bytes (30.7 MB), far beyond what a fuzzer should
// mutate, and any other length is rejected at once. So the input is split: the first byte's low
// bit says whether to keep the rest as it is (exercising the length check) or to tile the
// records it gives out to a full-size batch (exercising the record decoding, label check and
// class names); the first line of the rest, when the second bit is set, becomes
// batches.meta.txt ('|' separating its lines). Documented: std::runtime_error.
#include <algorithm>
#include <cstring>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "vbc/policy/dataset.hpp"

namespace {

constexpr std::size_t kRecordBytes = 3073;
constexpr std::size_t kBatchBytes = 10000 * kRecordBytes;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  vbc::fuzz::quiet_libraries();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t mode = data[0];
  const std::uint8_t* rest = data + 1;
  std::size_t rest_size = size - 1;
  const auto dir = vbc::fuzz::scratch_dir() / "cifar";
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / "batches.meta.txt");
  if (mode & 2) {
    const auto* nl = static_cast<const std::uint8_t*>(std::memchr(rest, '\n', rest_size));
    const std::size_t meta_size = nl ? static_cast<std::size_t>(nl - rest) : rest_size;
    std::string meta(reinterpret_cast<const char*>(rest), meta_size);
    std::replace(meta.begin(), meta.end(), '|', '\n');
    vbc::fuzz::write_input("cifar/batches.meta.txt", reinterpret_cast<const std::uint8_t*>(meta.data()),
                           meta.size());
    rest += nl ? meta_size + 1 : meta_size;
    rest_size -= nl ? meta_size + 1 : meta_size;
  }
  if ((mode & 1) && rest_size > 0) {
    std::vector<std::uint8_t> batch(kBatchBytes);
    for (std::size_t i = 0; i < kBatchBytes; i += rest_size) {
      std::copy_n(rest, std::min(rest_size, kBatchBytes - i), batch.begin() + static_cast<long>(i));
    }
    vbc::fuzz::write_input("cifar/test_batch.bin", batch.data(), batch.size());
  } else {
    vbc::fuzz::write_input("cifar/test_batch.bin", rest, rest_size);
  }
  try {
    (void)vbc::policy::read_cifar10(dir, vbc::policy::DataPart::kTest);
  } catch (const std::runtime_error&) {
    // The documented rejection of a bad batch.
  } catch (const std::exception& e) {
    vbc::fuzz::unexpected_exception(e);
  }
  return 0;
}
