#include "exorehab/common/atomic_file.hpp"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string_view>
#include <system_error>

namespace exorehab::common {
namespace {

/// The marker between a file's name and the writer's process id.
constexpr std::string_view kTemporaryMarker = ".tmp.";

/// The writer's process id of a temporary's file name, or 0 when the name is not one.
pid_t writerOf(const std::string& name) {
  const std::size_t at = name.rfind(kTemporaryMarker);
  if (at == std::string::npos || at == 0) return 0;
  const char* first = name.data() + at + kTemporaryMarker.size();
  const char* last = name.data() + name.size();
  pid_t pid = 0;
  const auto [end, error] = std::from_chars(first, last, pid);
  if (error != std::errc() || end != last || first == last || pid <= 0) return 0;
  return pid;
}

bool processExists(pid_t pid) {
  return ::kill(pid, 0) == 0 || errno == EPERM;  // EPERM: it exists, owned by someone else
}

}  // namespace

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

int removeStaleTemporaries(const std::string& directory) {
  std::error_code error;
  int removed = 0;
  for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
    const pid_t writer = writerOf(entry.path().filename().string());
    if (writer == 0 || !entry.is_regular_file(error) || processExists(writer)) continue;
    if (std::filesystem::remove(entry.path(), error)) ++removed;
  }
  return removed;
}

}  // namespace exorehab::common
