// Subcommands of the one `exorehab` command register themselves here, one file each.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace exorehab::apps {

/// One subcommand: `setup` adds its options to `sub` and sets `sub.callback(...)`.
struct Command {
  std::string name;
  std::string description;
  std::function<void(CLI::App& sub)> setup;
};

/// All registered subcommands, in registration order.
std::vector<Command>& commandRegistry();

/// Static registrar: `static RegisterCommand registered{{"plan", "...", setupPlan}};`
struct RegisterCommand {
  explicit RegisterCommand(Command command) { commandRegistry().push_back(std::move(command)); }
};

}  // namespace exorehab::apps
