// t3dv: the command-line tool. Each subcommand lives in its own tools/cmd_<name>.cpp and
// registers itself; this file parses, sets up the shared thread pool and dispatches.
#include <malloc.h>
#include <tbb/global_control.h>

#include <iostream>
#include <map>
#include <memory>

#include "cli.h"
#include "t3dv/io.h"
#include "t3dv/version.h"

#define T3DV_STR_(x) #x
#define T3DV_STR(x) T3DV_STR_(x)

namespace {
// `t3dv --version`: the SDK and format versions of t3dv/version.h (generated from the project's).
const char kVersionText[] =
    "t3dv " T3DV_VERSION_STRING "\n"
    "SDK " T3DV_VERSION_STRING " (ABI " T3DV_STR(T3DV_ABI_VERSION) ")\n"
    ".t3dv format " T3DV_FORMAT_VERSION_STRING " (reads 1.x and " T3DV_STR(
        T3DV_FORMAT_VERSION_MAJOR) ".x)";
}  // namespace

int main(int argc, char** argv) {
  using namespace t3dv::cli;
  // Draco allocates ~10 MB per keyframe decode; glibc's default dynamic thresholds hand that
  // back to the kernel and page-fault it in again on the next keyframe (16 ms instead of 7).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  // An interrupted write (Ctrl-C, kill, a closed terminal) removes its temporary files.
  t3dv::remove_temporaries_on_signals();
  CLI::App app{"t3dv — content-based compression, skimming and description of 3D video"};
  app.require_subcommand(1);
  app.set_version_flag("--version", kVersionText);
  CommonOptions common;
  std::map<CLI::App*, CommandRun> runs;
  for (RegisteredCommand& cmd : command_registry()) {
    CommandRun run = cmd.setup(app, common);
    CLI::App* sub = app.get_subcommand(cmd.name);
    add_common_options(sub, common);
    runs[sub] = std::move(run);
  }
  // An unknown first word is bad usage even when --help follows it (CLI11 would print the root
  // help and succeed), so scripts can tell which subcommands this build has.
  if (argc > 1 && argv[1][0] != '-' && !runs.empty()) {
    const std::string first = argv[1];
    bool known = false;
    for (auto& [sub, run] : runs) known = known || sub->get_name() == first;
    if (!known) {
      std::cerr << "t3dv: unknown subcommand '" << first << "' (t3dv --help lists them)\n";
      return kExitUsage;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);  // prints help (exit 0) or the usage error
    return code == 0 ? kExitOk : kExitUsage;
  }
  std::unique_ptr<tbb::global_control> threads;
  if (common.threads > 0) {
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    std::size_t(common.threads));
  }
  for (auto& [sub, run] : runs) {
    if (sub->parsed()) {
      try {
        return run();
      } catch (const std::exception& e) {
        std::cerr << "t3dv " << sub->get_name() << ": internal error: " << e.what() << "\n";
        return kExitFailure;
      }
    }
  }
  return kExitUsage;
}
