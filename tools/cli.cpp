#include "cli.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>

#include "t3dv/io.h"

namespace t3dv::cli {

std::vector<RegisteredCommand>& command_registry() {
  static std::vector<RegisteredCommand> registry;
  return registry;
}

CommandRegistration::CommandRegistration(const char* name, CommandSetup setup) {
  command_registry().push_back({name, std::move(setup)});
}

void add_common_options(CLI::App* sub, CommonOptions& common) {
  sub->add_option("-j,--threads", common.threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(0, 1024));
  sub->add_flag("--quiet,-q", common.quiet, "No progress output");
  sub->add_option("--fps", common.fps, "Capture frame rate (else labels.json, else 25)")
      ->check(CLI::Range(0.001, 1000.0));
}

int fail(const std::string& command, const Status& status) {
  std::cerr << "t3dv " << command << ": error: " << status.to_string() << "\n";
  return kExitFailure;
}

Status write_text_output(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::cout << text;
    std::cout.flush();
    return std::cout ? Status() : io_error("writing to standard output failed");
  }
  return write_file_atomic(path, text.data(), text.size());
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

struct Progress::State {
  std::string label;
  std::size_t total = 0;
  std::atomic<std::size_t> done{0};
  bool enabled = false;
  bool finished = false;
  std::mutex mutex;
  std::chrono::steady_clock::time_point start, last_draw;

  void draw(bool force) {
    const auto now = std::chrono::steady_clock::now();
    if (!force && now - last_draw < std::chrono::milliseconds(100)) return;
    last_draw = now;
    const std::size_t d = std::min(done.load(), total);
    const double frac = total ? double(d) / double(total) : 1.0;
    const double elapsed = std::chrono::duration<double>(now - start).count();
    const int width = 30;
    const int filled = int(frac * width);
    std::string bar(std::size_t(filled), '#');
    bar.resize(width, '-');
    char eta[32] = "";
    if (d > 0 && d < total) {
      const double left = elapsed / double(d) * double(total - d);
      std::snprintf(eta, sizeof eta, " ETA %dm%02ds", int(left) / 60, int(left) % 60);
    } else if (d >= total) {
      std::snprintf(eta, sizeof eta, " %.1fs", elapsed);
    }
    std::fprintf(stderr, "\r%-12s [%s] %zu/%zu%s\033[K", label.c_str(), bar.c_str(), d, total, eta);
    std::fflush(stderr);
  }
};

Progress::Progress(std::string label, std::size_t total, bool quiet) : s_(new State) {
  s_->label = std::move(label);
  s_->total = total;
  s_->enabled = !quiet && isatty(STDERR_FILENO);
  s_->start = s_->last_draw = std::chrono::steady_clock::now();
  if (s_->enabled) s_->draw(true);
}

Progress::~Progress() {
  finish();
  delete s_;
}

void Progress::advance(std::size_t n) {
  s_->done += n;
  if (!s_->enabled) return;
  std::unique_lock lock(s_->mutex, std::try_to_lock);
  if (lock.owns_lock()) s_->draw(false);
}

void Progress::finish() {
  std::lock_guard lock(s_->mutex);
  if (s_->finished) return;
  s_->finished = true;
  if (s_->enabled) {
    s_->draw(true);
    std::fputc('\n', stderr);
  }
}

}  // namespace t3dv::cli
