#include "cli.h"

#include <unistd.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <utility>

#include "t3dv/io.h"

namespace t3dv::cli {

std::vector<RegisteredCommand>& command_registry() {
  static std::vector<RegisteredCommand> registry;
  return registry;
}

CommandRegistration::CommandRegistration(const char* name, CommandSetup setup) {
  command_registry().push_back({name, std::move(setup)});
}

namespace check {

namespace {
std::string interval_text(double lo, double hi, bool lo_open) {
  return std::string(lo_open ? "(" : "[") + number_text(lo) + ", " + number_text(hi) + "]";
}
}  // namespace

CLI::Validator real(double lo, double hi, bool lo_open) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const char* b = text.c_str();
        char* end = nullptr;
        const double v = text.empty() || std::isspace(static_cast<unsigned char>(text[0]))
                             ? std::nan("")
                             : std::strtod(b, &end);
        if (!std::isfinite(v) || end != b + text.size() ||
            text.find_first_of("xXnNiI") != std::string::npos)
          return "'" + text + "' is not a finite decimal number";
        if (v < lo || v > hi || (lo_open && v == lo))
          return text + " is outside " + interval_text(lo, hi, lo_open);
        return {};
      },
      "REAL in " + interval_text(lo, hi, lo_open));
}

CLI::Validator integer(long long lo, long long hi) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        const std::size_t digits = text.size() - (!text.empty() && text[0] == '-' ? 1 : 0);
        if (digits == 0 || digits > 18 ||
            text.find_first_not_of("0123456789", text.size() - digits) != std::string::npos)
          return "'" + text + "' is not a decimal integer";
        const long long v = std::stoll(text);
        if (v < lo || v > hi)
          return text + " is outside " + std::to_string(lo) + ".." + std::to_string(hi);
        return {};
      },
      "INT in " + std::to_string(lo) + ".." + std::to_string(hi));
}

CLI::Validator non_empty() {
  return CLI::Validator(
      [](std::string& text) -> std::string { return text.empty() ? "must not be empty" : ""; },
      "TEXT");
}

}  // namespace check

void add_common_options(CLI::App* sub, CommonOptions& common) {
  sub->add_option("-j,--threads", common.threads, "Worker threads (default: all cores)")
      ->check(check::integer(0, 1024));
  sub->add_flag("--quiet,-q", common.quiet, "No progress output");
  sub->add_option("--fps", common.fps, "Capture frame rate (else labels.json, else 25)")
      ->check(check::real(kMinFps, kMaxFps));
}

int fail(const std::string& command, const Status& status) {
  std::cerr << "t3dv " << command << ": error: " << status.to_string() << "\n";
  return kExitFailure;
}

int usage_error(const std::string& command, const Status& status) {
  std::cerr << "t3dv " << command << ": error: " << status.to_string() << "\n";
  return kExitUsage;
}

namespace {

namespace fs = std::filesystem;

/// What a file is to the output checks, by its extension.
enum class InputKind {
  kOther,    // read by itself (a .t3dv, a .t3da, ...)
  kCapture,  // a mesh (a one-frame capture) or a frame list: expanded to the capture's files
  kSidecar,  // beside a capture's frames, read with them: a material, a texture, labels.json
};

/// The one table input_files and capture_input_files classify paths by (lower-case
/// extensions); a directory is a capture whatever its name.
constexpr std::pair<const char*, InputKind> kInputKinds[] = {
    {".obj", InputKind::kCapture}, {".ply", InputKind::kCapture},  {".txt", InputKind::kCapture},
    {".lst", InputKind::kCapture}, {".list", InputKind::kCapture}, {".mtl", InputKind::kSidecar},
    {".png", InputKind::kSidecar}, {".jpg", InputKind::kSidecar},  {".jpeg", InputKind::kSidecar},
    {".tif", InputKind::kSidecar}, {".tiff", InputKind::kSidecar}, {".bmp", InputKind::kSidecar},
    {".tga", InputKind::kSidecar}, {".exr", InputKind::kSidecar},  {".json", InputKind::kSidecar},
};

InputKind input_kind(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  for (const auto& [e, kind] : kInputKinds)
    if (ext == e) return kind;
  return InputKind::kOther;
}

}  // namespace

Status check_output_not_input(const std::string& output, const std::vector<std::string>& inputs) {
  std::error_code ec;
  if (!fs::exists(output, ec)) return {};  // a new file cannot be an input
  for (const std::string& in : inputs) {
    std::error_code eq;
    if (fs::equivalent(output, in, eq))
      return invalid_argument("the output " + output + " is the input " + in +
                              "; writing it would destroy the input");
  }
  return {};
}

Status check_output_writable(const std::string& output) {
  if (output.empty()) return invalid_argument("the output path is empty");
  const fs::path target(output);
  std::error_code ec;
  if (fs::is_directory(target, ec))
    return invalid_argument(output + ": is a directory; give a file name");
  return check_directory_writable(
             (target.has_parent_path() ? target.parent_path() : fs::path(".")).string())
      .with_context("cannot write " + output);
}

Result<std::vector<std::string>> capture_input_files(const std::string& capture_path) {
  T3DV_ASSIGN_OR_RETURN(const Capture capture, open_capture(capture_path, 25.0));
  return capture_input_files(capture);
}

std::vector<std::string> capture_input_files(const Capture& capture) {
  std::vector<std::string> files = capture.frame_paths;
  std::error_code ec;
  if (fs::is_regular_file(capture.source, ec)) files.push_back(capture.source);  // a list or a mesh
  if (!capture.labels_path.empty()) files.push_back(capture.labels_path);
  std::set<fs::path> dirs;
  for (const std::string& f : capture.frame_paths) dirs.insert(fs::path(f).parent_path());
  for (const fs::path& d : dirs) {
    std::error_code list_ec;
    for (fs::directory_iterator it(d.empty() ? fs::path(".") : d, list_ec), end;
         !list_ec && it != end; it.increment(list_ec))
      if (input_kind(it->path()) == InputKind::kSidecar) files.push_back(it->path().string());
  }
  return files;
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

Result<ImageInfo> TextureChecks::check(const std::string& resolved_path) {
  {
    std::lock_guard lock(mutex_);
    if (auto it = done_.find(resolved_path); it != done_.end()) return it->second;
  }
  Result<ImageInfo> r = check_texture_file(resolved_path);  // outside the lock: slow
  std::lock_guard lock(mutex_);
  return done_.emplace(resolved_path, std::move(r)).first->second;
}

Status TextureChecks::check_mesh(const Mesh& mesh, const std::string& mesh_path) {
  for (const Material& m : mesh.materials) {
    if (m.texture.empty()) continue;
    const Result<ImageInfo> r = check(resolve_texture_path(mesh_path, m.texture));
    if (!r.ok()) return r.status().with_context(mesh_path + ": texture " + m.texture);
  }
  return {};
}

Result<std::vector<std::string>> input_files(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec) || input_kind(path) == InputKind::kCapture)
    return capture_input_files(path);
  return std::vector<std::string>{path};
}

int check_output_paths(const std::string& command, const std::string& output,
                       const std::vector<std::string>& inputs) {
  if (output == "-") return kExitOk;
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    if (in.empty()) continue;
    auto expanded = input_files(in);
    if (!expanded.ok()) return fail(command, expanded.status());
    files.insert(files.end(), expanded->begin(), expanded->end());
  }
  if (const Status s = check_output_not_input(output, files); !s.ok())
    return usage_error(command, s);
  if (const Status s = check_output_writable(output); !s.ok()) return fail(command, s);
  return kExitOk;
}

}  // namespace t3dv::cli
