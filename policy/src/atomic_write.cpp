#include "atomic_write.hpp"

#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace vbc::policy::detail {

namespace fs = std::filesystem;

fs::path temp_sibling(const fs::path& target) {
  fs::path temp = target;
  temp.replace_filename(target.stem().string() + ".tmp-" + std::to_string(::getpid()) +
                        target.extension().string());
  return temp;
}

void write_text_atomically(const fs::path& file, const std::string& text) {
  const fs::path temp = temp_sibling(file);
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot open '" + temp.string() + "' for writing");
    out << text;
    out.flush();
    if (!out) {
      std::error_code ec;
      fs::remove(temp, ec);
      throw std::runtime_error("write error on '" + temp.string() + "'");
    }
  }
  std::error_code ec;
  fs::rename(temp, file, ec);
  if (ec) {
    fs::remove(temp, ec);
    throw std::runtime_error("cannot write '" + file.string() + "': " + ec.message());
  }
}

std::string read_text(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + file.string() + "'");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace vbc::policy::detail
