// Shared plumbing of the t3dv command-line tool: subcommand registry, common options, error
// reporting and exit codes, JSON output, the progress bar.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "t3dv/status.h"

namespace t3dv::cli {

/// Exit codes of every subcommand (DESIGN.md): 0 success, 1 bad input or failure, 2 bad usage.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;

/// Options every subcommand accepts after its name.
struct CommonOptions {
  int threads = 0;  ///< -j N; 0 = all cores
  bool quiet = false;
  std::optional<double> fps;
};

/// A subcommand: `setup` adds it and its options to the root app and returns the function
/// that runs it after parsing (returning the exit code).
using CommandRun = std::function<int()>;
using CommandSetup = std::function<CommandRun(CLI::App& root, const CommonOptions& common)>;

/// Registers a subcommand; used by a static `CommandRegistration` in each tools/cmd_*.cpp.
struct CommandRegistration {
  CommandRegistration(const char* name, CommandSetup setup);
};
struct RegisteredCommand {
  std::string name;
  CommandSetup setup;
};
std::vector<RegisteredCommand>& command_registry();

/// Adds -j, --quiet and --fps to a subcommand (bound to the shared CommonOptions).
void add_common_options(CLI::App* sub, CommonOptions& common);

/// Prints "t3dv <cmd>: error: <status>" on stderr and returns kExitFailure.
int fail(const std::string& command, const Status& status);

/// Writes text to a file atomically, or to stdout when path is "-" or empty.
Status write_text_output(const std::string& path, const std::string& text);

/// Formats a double for JSON-like output; infinite/NaN become null.
std::string json_number(double v);

/// A progress bar on stderr, drawn only when stderr is a terminal and not --quiet.
/// Thread-safe `advance`; redraws at most ~10 times a second; shows the ETA.
class Progress {
 public:
  Progress(std::string label, std::size_t total, bool quiet);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;
  void advance(std::size_t n = 1);
  void finish();

 private:
  struct State;
  State* s_;
};

}  // namespace t3dv::cli
