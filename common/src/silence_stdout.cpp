#include "vbc/common/silence_stdout.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cstdio>
#include <iostream>

namespace vbc::common {

SilenceStdout::SilenceStdout() {
  std::cout.flush();
  std::fflush(stdout);
  saved_ = ::dup(STDOUT_FILENO);
  const int null = ::open("/dev/null", O_WRONLY);
  if (null >= 0 && saved_ >= 0) ::dup2(null, STDOUT_FILENO);
  if (null >= 0) ::close(null);
}

SilenceStdout::~SilenceStdout() {
  std::cout.flush();
  std::fflush(stdout);
  if (saved_ >= 0) {
    ::dup2(saved_, STDOUT_FILENO);
    ::close(saved_);
  }
}

}  // namespace vbc::common
