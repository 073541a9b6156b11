#include "exorehab/common/atomic_file.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>

namespace exorehab::common {

void writeFileAtomically(const std::string& path,
                         const std::function<void(std::ostream& out)>& write) {
  const std::filesystem::path target(path);
  std::filesystem::path temporary = target;
  temporary += ".tmp." + std::to_string(::getpid());
  const auto discard = [&temporary] {
    std::error_code ignored;
    std::filesystem::remove(temporary, ignored);
  };
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + temporary.string() + "'");
    try {
      write(out);
    } catch (...) {
      out.close();
      discard();
      throw;
    }
    out.flush();
    out.close();
    if (!out) {
      discard();
      throw std::runtime_error("error while writing '" + temporary.string() + "'");
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, target, error);
  if (error) {
    discard();
    throw std::runtime_error("cannot rename '" + temporary.string() + "' to '" + path +
                             "': " + error.message());
  }
}

}  // namespace exorehab::common
