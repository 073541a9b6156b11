// `exorehab report DIR -o REPORT_DIR`: one self-contained HTML page (REPORT_DIR/index.html) for a
// walk, a stability map or a campaign directory, written by python/report.py with Debian's
// /usr/bin/python3 and matplotlib (the figures are those of python/plot_*.py, embedded).
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "command_registry.hpp"

namespace exorehab::apps {
namespace {

// Debian's interpreter, the one with python3-matplotlib (another python3 may come first on PATH).
constexpr const char* kPython = "/usr/bin/python3";

struct ReportOptions {
  std::string directory;
  std::string output;
};

std::string shellWord(const std::string& text) {
  std::string out = "'";
  for (const char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

void runReport(const ReportOptions& options) {
  if (!std::filesystem::is_directory(options.directory)) {
    throw std::invalid_argument("report: " + options.directory + " is not a directory");
  }
  const std::string script = std::string(EXOREHAB_SOURCE_DIR) + "/python/report.py";
  if (!std::filesystem::is_regular_file(script)) {
    throw std::runtime_error("report: " + script + " is missing");
  }
  if (!std::filesystem::exists(kPython)) {
    throw std::runtime_error(std::string("report: ") + kPython +
                             " is missing (Debian: python3-matplotlib python3-numpy)");
  }
  const std::string command = std::string(kPython) + " " + shellWord(script) + " " +
                              shellWord(options.directory) + " -o " + shellWord(options.output) +
                              " --version " + shellWord(EXOREHAB_VERSION);
  const int status = std::system(command.c_str());
  if (status != 0) {
    throw std::runtime_error("report: python/report.py failed (its message is above)");
  }
}

void setupReport(CLI::App& sub) {
  auto options = std::make_shared<ReportOptions>();
  sub.add_option("DIR", options->directory,
                 "a walk (exorehab walk -o), map (exorehab map -o) or campaign directory")
      ->required();
  sub.add_option("-o,--output", options->output, "report directory (index.html is written there)")
      ->required();
  sub.callback([options] { runReport(*options); });
}

const RegisterCommand registered{
    {"report", "write the HTML report of a walk, map or campaign directory", setupReport}};

}  // namespace
}  // namespace exorehab::apps
