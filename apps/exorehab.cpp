// The one `exorehab` command: every subcommand registers itself through command_registry.hpp.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <exception>
#include <iostream>

#include "command_registry.hpp"

namespace exorehab::apps {
std::vector<Command>& commandRegistry() {
  static std::vector<Command> registry;
  return registry;
}
}  // namespace exorehab::apps

int main(int argc, char** argv) {
  CLI::App app{"exorehab: patient-driven balance planning for a self-balanced exoskeleton"};
  app.require_subcommand(1);
  auto& registry = exorehab::apps::commandRegistry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (auto& command : registry) {
    CLI::App* sub = app.add_subcommand(command.name, command.description);
    command.setup(*sub);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "exorehab: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
