// Shared plumbing of the t3dv command-line tool: subcommand registry, common options, error
// reporting and exit codes, JSON output, the progress bar.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "t3dv/io.h"
#include "t3dv/status.h"

namespace t3dv::cli {

/// Exit codes of every subcommand (README "The command line"): 0 success, 1 bad input or
/// failure, 2 bad usage.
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

/// The value rules of every subcommand's options, one set for all: a value that breaks them is
/// bad usage (exit 2) and CLI11's message names the option. Validators see the text as typed.
namespace check {
/// A finite decimal real (no NaN, no infinity) in [lo, hi], or (lo, hi] with `lo_open`.
CLI::Validator real(double lo, double hi, bool lo_open = false);
/// A decimal integer in [lo, hi]: digits with an optional '-' (no '+', no 0x, no blanks).
CLI::Validator integer(long long lo, long long hi);
/// Not the empty string.
CLI::Validator non_empty();
}  // namespace check

/// Adds -j, --quiet and --fps to a subcommand (bound to the shared CommonOptions).
void add_common_options(CLI::App* sub, CommonOptions& common);

/// Prints "t3dv <cmd>: error: <status>" on stderr and returns kExitFailure.
int fail(const std::string& command, const Status& status);

/// Writes text to a file atomically, or to stdout when path is "-" or empty.
Status write_text_output(const std::string& path, const std::string& text);

/// Refuses, before any work starts, a command whose output would replace one of its inputs:
/// the same file by device and inode (so also through links, `.` and `..`). `inputs` are the
/// files the command reads (directories are expanded by the caller). Errors: kInvalidArgument
/// naming both paths (reported as bad usage).
Status check_output_not_input(const std::string& output, const std::vector<std::string>& inputs);

/// Checks up front that `output` (a file to be written) can be written: its directory exists
/// and takes a new file, and it is not a directory itself. Errors: kNotFound, kIoError,
/// kInvalidArgument.
Status check_output_writable(const std::string& output);

/// The files a capture's encode reads: its frames, labels.json, and the material and image
/// files beside the frames (their textures). Opens the capture (open_capture) to list them.
Result<std::vector<std::string>> capture_input_files(const std::string& capture_path);
/// The same for a capture already open: `capture.source` as open_capture was given it.
std::vector<std::string> capture_input_files(const Capture& capture);

/// The files reading `path` means: a capture's (capture_input_files) for a capture directory,
/// a frame list (itself included) or a mesh; otherwise `path` itself. Files are told apart by
/// one table of extensions (cli.cpp, kInputKinds: .obj .ply .txt .lst .list are captures).
Result<std::vector<std::string>> input_files(const std::string& path);

/// For a command about to write `output` ("-" is standard output: nothing to check) from
/// `inputs` (paths as given, expanded by input_files): check_output_not_input (bad usage), then
/// check_output_writable (failure). Prints the error and returns its exit code, or kExitOk.
int check_output_paths(const std::string& command, const std::string& output,
                       const std::vector<std::string>& inputs);

/// Every texture a command's meshes reference is decoded whole once (check_texture_file), so a
/// truncated or unreadable image is an error naming the file; thread-safe.
class TextureChecks {
 public:
  Result<ImageInfo> check(const std::string& resolved_path);
  /// Checks every texture of `mesh`, read from `mesh_path`.
  Status check_mesh(const Mesh& mesh, const std::string& mesh_path);

 private:
  std::mutex mutex_;
  std::map<std::string, Result<ImageInfo>> done_;
};

/// Prints "t3dv <cmd>: error: <status>" on stderr and returns kExitUsage.
int usage_error(const std::string& command, const Status& status);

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
