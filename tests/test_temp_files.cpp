// Temporary files of writes in progress: removed on SIGINT, SIGTERM and SIGHUP; a writer killed
// by SIGKILL leaves its temporaries, which the next write to the same target recognises and
// removes; a live writer's are never touched. StagedDirectory's files appear together or not at
// all. Writers run in forked children, so that a signal ends a process of the test's own.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scratch_dir.h"
#include "t3dv/container.h"
#include "t3dv/io.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// Forks a child that runs `body` (which must not return while the test needs it alive) and
/// writes one byte to the returned pipe when it is ready. Returns the pid.
pid_t start_writer(const std::function<void()>& body) {
  int ready[2];
  EXPECT_EQ(::pipe(ready), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    // The child must not outlive a test that failed before killing it (ctest would wait on the
    // output pipe it holds).
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    ::close(ready[0]);
    remove_temporaries_on_signals();
    body();
    const char c = 1;
    if (::write(ready[1], &c, 1) != 1) ::_exit(3);
    for (;;) ::pause();
  }
  ::close(ready[1]);
  char c = 0;
  EXPECT_EQ(::read(ready[0], &c, 1), 1);
  ::close(ready[0]);
  return pid;
}

/// A ContainerWriter whose temporary file (and faststart data file) exists until the process
/// ends; the writer is never finished.
void open_writer(const fs::path& target) {
  WriterOptions o;
  o.frame_count = 1;
  o.faststart = true;
  static std::optional<ContainerWriter> writer;  // kept alive until the signal
  auto w = ContainerWriter::create(target.string(), o);
  if (!w.ok()) ::_exit(4);
  writer.emplace(std::move(*w));
}

/// ".<pid>." as it stands in a temporary name (built by appends: g++ 12 warns falsely,
/// -Wrestrict, on "." + std::string temporaries).
std::string pid_field(pid_t pid) {
  std::string s(1, '.');
  s.append(std::to_string(pid)).append(1, '.');
  return s;
}

int wait_signal(pid_t pid) {
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, 0), pid);
  return WIFSIGNALED(status) ? WTERMSIG(status) : -1;
}

TEST(TempFiles, WriterTemporariesAreNamedForTheirTargetAndOwner) {
  const fs::path dir = test::scratch_dir("t3dv_tmp_names");
  const pid_t pid = start_writer([&] { open_writer(dir / "out.t3dv"); });
  const std::vector<std::string> names = entries(dir);
  ASSERT_EQ(names.size(), 2u);  // the file and the faststart data file
  for (const std::string& n : names) {
    EXPECT_EQ(n.rfind(".out.t3dv.", 0), 0u) << n;
    EXPECT_NE(n.find(pid_field(pid)), std::string::npos) << n;
    EXPECT_EQ(n.substr(n.size() - 9), ".t3dv-tmp") << n;
  }
  ::kill(pid, SIGKILL);
  wait_signal(pid);
}

TEST(TempFiles, CatchableSignalsRemoveTheTemporariesOfWritesInProgress) {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    const fs::path dir = test::scratch_dir("t3dv_tmp_signal");
    const pid_t pid = start_writer([&] {
      open_writer(dir / "out.t3dv");
      auto staged = StagedDirectory::begin((dir / "frames").string());
      if (!staged.ok()) ::_exit(5);
      std::ofstream(staged->path_for("frame_00000.obj")) << "v 0 0 0\n";
      static std::optional<StagedDirectory> keep;
      keep.emplace(std::move(*staged));
    });
    EXPECT_EQ(entries(dir).size(), 3u);
    ::kill(pid, sig);
    EXPECT_EQ(wait_signal(pid), sig) << "the process must still end by the signal";
    EXPECT_TRUE(entries(dir).empty()) << "signal " << sig << " left " << entries(dir).front();
  }
}

TEST(TempFiles, AKilledWritersTemporariesGoWithTheNextWriteButALiveWritersStay) {
  const fs::path dir = test::scratch_dir("t3dv_tmp_stale");
  const pid_t dead = start_writer([&] { open_writer(dir / "out.t3dv"); });
  ::kill(dead, SIGKILL);
  wait_signal(dead);
  ASSERT_EQ(entries(dir).size(), 2u) << "SIGKILL cannot be caught: the files stay";
  // A writer of another target leaves them; the next writer of out.t3dv removes them.
  const pid_t other = start_writer([&] { open_writer(dir / "other.t3dv"); });
  EXPECT_EQ(entries(dir).size(), 4u);
  const pid_t live = start_writer([&] { open_writer(dir / "out.t3dv"); });
  auto owned_by_live_writers = [&](const std::string& n) {
    return n.find(pid_field(live)) != std::string::npos ||
           n.find(pid_field(other)) != std::string::npos;
  };
  std::vector<std::string> left = entries(dir);
  EXPECT_EQ(left.size(), 4u);
  for (const std::string& n : left) EXPECT_TRUE(owned_by_live_writers(n)) << n;
  // A write to out.t3dv while the live writer runs removes none of its files.
  const std::string bytes = "x";
  ASSERT_TRUE(write_file_atomic((dir / "out.t3dv").string(), bytes.data(), 1).ok());
  left = entries(dir);
  EXPECT_EQ(left.size(), 5u);
  for (const std::string& n : left) {
    if (n == "out.t3dv") continue;
    EXPECT_TRUE(owned_by_live_writers(n)) << n;
  }
  ::kill(live, SIGKILL);
  ::kill(other, SIGKILL);
  wait_signal(live);
  wait_signal(other);
}

TEST(StagedDirectory, FilesAppearOnlyOnCommitAndAnAbandonedStageLeavesNothing) {
  const fs::path dir = test::scratch_dir("t3dv_staged");
  {
    auto s = StagedDirectory::begin((dir / "a" / "b" / "new").string());
    ASSERT_TRUE(s.ok()) << s.status().to_string();
    std::ofstream(s->path_for("x.txt")) << "x";
    EXPECT_FALSE(fs::exists(dir / "a" / "b" / "new"));
  }
  EXPECT_TRUE(entries(dir).empty()) << "the parents it made must go too";
  {
    auto s = StagedDirectory::begin((dir / "new").string());
    ASSERT_TRUE(s.ok());
    std::ofstream(s->path_for("x.txt")) << "x";
    ASSERT_TRUE(s->commit().ok());
    EXPECT_EQ(entries(dir / "new"), std::vector<std::string>{"x.txt"});
  }
  std::ofstream(dir / "new" / "y.txt") << "old y";
  {
    auto s = StagedDirectory::begin((dir / "new").string());
    ASSERT_TRUE(s.ok());
    std::ofstream(s->path_for("y.txt")) << "new y";
    std::ofstream(s->path_for("z.txt")) << "z";
    const std::vector<std::string> before = {"x.txt", "y.txt"};
    std::vector<std::string> now = entries(dir / "new");
    now.erase(
        std::remove_if(now.begin(), now.end(), [](const std::string& n) { return n[0] == '.'; }),
        now.end());
    EXPECT_EQ(now, before) << "nothing visible before commit";
    ASSERT_TRUE(s->commit().ok());
  }
  EXPECT_EQ(entries(dir / "new"), (std::vector<std::string>{"x.txt", "y.txt", "z.txt"}));
  std::ifstream y(dir / "new" / "y.txt");
  std::string text;
  std::getline(y, text);
  EXPECT_EQ(text, "new y");
  std::ofstream(dir / "file") << "f";
  EXPECT_EQ(StagedDirectory::begin((dir / "file").string()).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace t3dv
