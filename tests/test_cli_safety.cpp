// No command destroys its input or leaves half an output (the tool, T3DV_TOOL): outputs equal
// to inputs are refused before any work, failed multi-file outputs leave the directory as it
// was, bad option values are bad usage everywhere, bad textures and frame gaps are errors that
// name the file, and errors name labels.json with its line and column.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "scratch_dir.h"
#include "tool_run.h"

namespace t3dv {
namespace {

namespace fs = std::filesystem;
using test::run_tool;
using test::ToolRun;

std::string q(const fs::path& p) {
  return "'" + p.string() + "'";
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_all(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
}

/// Every entry of a directory tree with its contents: compared before and after a command.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> s;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    s[rel] = e.is_regular_file() ? read_all(e.path()) : std::string("<dir>");
  }
  return s;
}

/// A small capture, its encode and its analysis, made once per test process.
struct Fixture {
  fs::path root, capture, t3dv, t3da;
};

const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    x.root = test::scratch_dir("t3dv_cli_safety");
    x.capture = x.root / "cap";
    x.t3dv = x.root / "cap.t3dv";
    x.t3da = x.root / "cap.t3da";
    const ToolRun s = run_tool("synth -o " + q(x.capture) + " --frames 4 --triangles 600 -q");
    EXPECT_EQ(s.code, 0) << s.err;
    const ToolRun e = run_tool("encode " + q(x.capture) + " -o " + q(x.t3dv) + " -q --quality 0");
    EXPECT_EQ(e.code, 0) << e.err;
    const ToolRun a = run_tool("analyze " + q(x.capture) + " -o " + q(x.t3da) + " -q");
    EXPECT_EQ(a.code, 0) << a.err;
    return x;
  }();
  return f;
}

/// A copy of the fixture's capture in a directory of the test's own.
fs::path copy_capture(const std::string& name) {
  const fs::path dir = test::scratch_dir(name);
  fs::copy(fixture().capture, dir / "cap", fs::copy_options::recursive);
  return dir / "cap";
}

// --- the output is one of the inputs ---------------------------------------------------------

struct WriterCase {
  std::string name;
  std::string args;  // with {out} for the output path
  std::vector<fs::path> inputs;
};

/// Every subcommand that writes, with its output set to each file it reads.
std::vector<WriterCase> writer_cases(const fs::path& cap, const fs::path& t3dv,
                                     const fs::path& t3da) {
  const fs::path frame = cap / "frame_00000.obj";
  const std::vector<fs::path> capture_files = {frame, cap / "frame_00002.obj", cap / "capture.mtl",
                                               cap / "texture.png", cap / "labels.json"};
  std::vector<WriterCase> cases;
  for (const fs::path& in : capture_files) {
    cases.push_back({"encode", "encode " + q(cap) + " -o {out} -q", {in}});
    cases.push_back({"analyze", "analyze " + q(cap) + " -o {out} -q", {in}});
    cases.push_back({"sim --matrix", "sim --matrix " + q(cap) + " -o {out} -q", {in}});
    cases.push_back({"report --reference",
                     "report " + q(t3dv) + " --reference " + q(cap) + " -o {out} -q",
                     {in}});
  }
  cases.push_back({"encode one mesh", "encode " + q(frame) + " -o {out} -q", {frame}});
  cases.push_back({"encode --analysis",
                   "encode " + q(cap) + " --analysis " + q(t3da) + " -o {out} -q",
                   {t3da}});
  cases.push_back({"encode --labels",
                   "encode " + q(cap) + " --labels " + q(cap / "labels.json") + " -o {out} -q",
                   {cap / "labels.json"}});
  cases.push_back({"sim --matrix t3da", "sim --matrix " + q(t3da) + " -o {out} -q", {t3da}});
  cases.push_back({"report", "report " + q(t3dv) + " -o {out} -q", {t3dv}});
  cases.push_back({"skim", "skim " + q(t3dv) + " --level 1 -o {out} -q", {t3dv}});
  cases.push_back({"decode one frame", "decode " + q(t3dv) + " --frames 0 -o {out} -q", {t3dv}});
  return cases;
}

TEST(CliSafety, EveryWriterRefusesItsInputAsOutput) {
  const Fixture& f = fixture();
  const fs::path dir = test::scratch_dir("t3dv_cli_same");
  const fs::path cap = dir / "cap", t3dv = dir / "cap.t3dv", t3da = dir / "cap.t3da";
  fs::copy(f.capture, cap, fs::copy_options::recursive);
  fs::copy_file(f.t3dv, t3dv);
  fs::copy_file(f.t3da, t3da);
  std::size_t spelling = 0;
  for (const WriterCase& c : writer_cases(cap, t3dv, t3da)) {
    for (const fs::path& in : c.inputs) {
      // The same file spelled three ways, in turn: as is, through '.' and '..', through a link.
      const fs::path link = dir / ("link_" + in.filename().string());
      fs::remove(link);
      fs::create_symlink(in, link);
      const fs::path spellings[] = {
          in, in.parent_path() / "." / ".." / in.parent_path().filename() / in.filename(), link};
      for (const fs::path& out : {in, spellings[1 + spelling++ % 2]}) {
        const auto before = snapshot(dir);
        std::string args = c.args;
        args.replace(args.find("{out}"), 5, q(out));
        const ToolRun r = run_tool(args);
        EXPECT_EQ(r.code, 2) << c.name << " -o " << out << ": " << r.err;
        EXPECT_NE(r.err.find("is the input"), std::string::npos) << c.name << ": " << r.err;
        EXPECT_EQ(snapshot(dir), before) << c.name << " -o " << out << " changed the files";
      }
      fs::remove(link);
    }
  }
}

TEST(CliSafety, ReportOntoItsInputKeepsTheInput) {
  const fs::path dir = test::scratch_dir("t3dv_cli_report");
  const fs::path t3dv = dir / "x.t3dv";
  fs::copy_file(fixture().t3dv, t3dv);
  const std::string before = read_all(t3dv);
  const ToolRun r = run_tool("report " + q(t3dv) + " -o " + q(t3dv));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(read_all(t3dv), before);
}

TEST(CliSafety, EncodeOntoItsOnlyFrameKeepsTheFrameAndWritesNothing) {
  const fs::path cap = copy_capture("t3dv_cli_frame");
  const auto before = snapshot(cap);
  const ToolRun r =
      run_tool("encode " + q(cap / "frame_00000.obj") + " -o " + q(cap / "frame_00000.obj"));
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_EQ(snapshot(cap), before);
}

// --- bad input ---------------------------------------------------------------------------------

TEST(CliSafety, TruncatedOrRandomTexturesAreErrorsNamingTheTexture) {
  const std::string png = read_all(fixture().capture / "texture.png");
  for (const std::string& bad : {png.substr(0, png.size() / 3), std::string(4096, '\x5a'),
                                 png.substr(0, 8) + std::string(2000, '\x11')}) {
    const fs::path cap = copy_capture("t3dv_cli_texture");
    write_all(cap / "texture.png", bad);
    const fs::path out = cap.parent_path() / "out.t3dv";
    const ToolRun e = run_tool("encode " + q(cap) + " -o " + q(out) + " -q");
    EXPECT_EQ(e.code, 1) << e.err;
    EXPECT_NE(e.err.find("texture.png"), std::string::npos) << e.err;
    EXPECT_FALSE(fs::exists(out));
    const ToolRun s = run_tool("stat " + q(cap) + " -q");
    EXPECT_EQ(s.code, 1) << s.out << s.err;
    EXPECT_NE(s.err.find("texture.png"), std::string::npos) << s.err;
    const ToolRun m = run_tool("metric " + q(cap) + " " + q(fixture().capture) + " -q");
    EXPECT_EQ(m.code, 1) << m.err;
    EXPECT_NE(m.err.find("texture.png"), std::string::npos) << m.err;
  }
}

TEST(CliSafety, AGapInTheFrameNumberingIsAnErrorNamingTheMissingFrame) {
  const fs::path cap = copy_capture("t3dv_cli_gap");
  fs::remove(cap / "frame_00002.obj");
  for (const std::string cmd : {"stat", "analyze", "encode"}) {
    const std::string out =
        std::string(cmd) == "stat" ? "" : " -o " + q(cap.parent_path() / ("o." + cmd));
    const ToolRun r = run_tool(cmd + " " + q(cap) + out + " -q");
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find("frame 2 missing between frame_00001.obj and frame_00003.obj"),
              std::string::npos)
        << cmd << ": " << r.err;
  }
}

TEST(CliSafety, BadOptionValuesAreBadUsageEverywhere) {
  const Fixture& f = fixture();
  const std::string cap = q(f.capture), t3dv = q(f.t3dv), t3da = q(f.t3da);
  const fs::path dir = test::scratch_dir("t3dv_cli_usage");
  const std::string out = q(dir / "out.t3dv"), outdir = q(dir / "frames");
  const std::vector<std::string> cases = {
      "encode " + cap + " -o " + out + " --tau nan",
      "encode " + cap + " -o " + out + " --tau 0",
      "encode " + cap + " -o " + out + " --fps nan",
      "encode " + cap + " -o " + out + " --fps inf",
      "encode " + cap + " -o " + out + " --fps 1e-300",
      "encode " + cap + " -o " + out + " --max-interpolation-error nan",
      "encode " + cap + " -o " + out + " --tail-margin nan",
      "encode " + cap + " -o " + out + " --quality 0x5",
      "encode " + cap + " -o " + out + " --quality 5.0",
      "encode " + cap + " -o " + out + " --quality ' 5'",
      "encode " + cap + " -o " + out + " --labels ''",
      "skim " + t3dv + " -o " + out + " --target-ratio nan",
      "skim " + t3dv + " -o " + out + " --level 0x1",
      "decode " + t3dv + " -o " + outdir + " --fps nan",
      "decode " + t3dv + " -o " + outdir + " --frames ''",
      "decode " + t3dv + " -o " + outdir + " --format stl",
      "decode " + t3dv + " -o " + outdir + " --skim 4",
      "describe " + t3da + " --tau nan",
      "describe " + t3da + " --tau 1e300",
      "recognize " + t3dv + " " + t3da + " --label-transfer 0x2",
      "recognize " + t3dv + " " + t3da + " --tau -0",
      "find " + t3dv + " --label x --tau nan",
      "synth -o " + outdir + " --frames 0x10",
      "synth -o " + outdir + " --seed -1",
      "report " + t3dv + " -o " + q(dir / "r.html") + " --max-matrix 1e3",
      "sim --matrix " + t3da + " -o " + q(dir / "m.png") + " --max-frames nan",
      "analyze " + cap + " -o " + q(dir / "a.t3da") + " --levels 9",
      "stat " + cap + " -j nan",
  };
  for (const std::string& c : cases) {
    const ToolRun r = run_tool(c);
    EXPECT_EQ(r.code, 2) << c << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << c;
  }
  EXPECT_TRUE(fs::is_empty(dir)) << "a refused command wrote something";
  // The numbers are printed as numbers, not 300-digit decimals.
  const ToolRun big = run_tool("describe " + t3da + " --tau 1e300");
  EXPECT_NE(big.err.find("1e300"), std::string::npos) << big.err;
  EXPECT_LT(big.err.size(), 400u) << big.err;
}

TEST(CliSafety, LabelsErrorsNameLabelsJsonWithLineAndColumnBeforeAnyWork) {
  const fs::path cap = copy_capture("t3dv_cli_labels");
  const fs::path out = cap.parent_path() / "out.t3dv";
  write_all(cap / "labels.json", "{\"fps\": 1e-300, \"frames\": []}");
  ToolRun r = run_tool("encode " + q(cap) + " -o " + q(out) + " -q");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("labels.json: \"fps\": fps 1e-300 outside [0.001, 1000]"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("out.t3dv"), std::string::npos) << r.err;
  write_all(cap / "labels.json", "{\"fps\": 25,\n \"frames\": [\n  {\"label\": \"a\"},,\n]}");
  r = run_tool("stat " + q(cap) + " -q");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("labels.json:3:18: malformed JSON"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(CliSafety, ErrorsNameTheFileOnce) {
  const fs::path dir = test::scratch_dir("t3dv_cli_once");
  const fs::path bad = dir / "x.t3dv";
  std::string bytes = read_all(fixture().t3dv);
  bytes.resize(bytes.size() / 2);
  write_all(bad, bytes);
  for (const std::string& args :
       {"decode " + q(bad) + " -o " + q(dir / "d"), "verify " + q(bad), "info " + q(bad)}) {
    const ToolRun r = run_tool(args);
    EXPECT_EQ(r.code, 1) << args;
    EXPECT_NE(r.err.find(bad.string()), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find(bad.string() + ": " + bad.string()), std::string::npos) << r.err;
  }
}

TEST(CliSafety, AMissingOutputDirectoryFailsBeforeTheEncode) {
  const fs::path dir = test::scratch_dir("t3dv_cli_nodir");
  const ToolRun r = run_tool("encode " + q(fixture().capture) + " -o " +
                             q(dir / "missing" / "out.t3dv") + " --json");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
  EXPECT_EQ(r.out, "") << "the encode ran";
  EXPECT_TRUE(fs::is_empty(dir));
}

// --- half outputs ------------------------------------------------------------------------------

const std::string kVectors = std::string(T3DV_SOURCE_DIR) + "/conformance/vectors";

TEST(CliSafety, AFailedDecodeLeavesNoNewDirectory) {
  // r15: frame 15's residual record names itself as its base; the frames before it decode.
  const std::string bad = kVectors + "/reject/r15_resd_base_not_preceding.t3dv";
  const fs::path dir = test::scratch_dir("t3dv_cli_decode_new");
  const ToolRun r = run_tool("decode '" + bad + "' -o " + q(dir / "new" / "frames") + " -q");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("frame 15"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_empty(dir)) << "left " << fs::directory_iterator(dir)->path();
}

TEST(CliSafety, AFailedDecodeLeavesAnExistingDirectoryAsItWas) {
  const std::string bad = kVectors + "/reject/r15_resd_base_not_preceding.t3dv";
  const fs::path dir = test::scratch_dir("t3dv_cli_decode_old");
  write_all(dir / "frame_00000.obj", "not the decoded frame\n");
  write_all(dir / "keep.txt", "kept\n");
  const auto before = snapshot(dir);
  for (const std::string fmt : {"obj", "ply"}) {
    const ToolRun r = run_tool("decode '" + bad + "' -o " + q(dir) + " -q --format " + fmt);
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(snapshot(dir), before);
  }
  // A good decode into the same directory replaces frame 0 and adds the rest.
  const ToolRun ok = run_tool("decode " + q(fixture().t3dv) + " -o " + q(dir) + " -q");
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_NE(read_all(dir / "frame_00000.obj"), "not the decoded frame\n");
  EXPECT_TRUE(fs::exists(dir / "frame_00003.obj"));
  EXPECT_EQ(read_all(dir / "keep.txt"), "kept\n");
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".t3dv-tmp"), std::string::npos) << e.path();
}

TEST(CliSafety, AFileNameForSeveralFramesIsBadUsageNotADirectory) {
  const fs::path dir = test::scratch_dir("t3dv_cli_decode_name");
  const std::string t3dv = q(fixture().t3dv);
  for (const std::string& args : {"--frames 0:3 -o " + q(dir / "f.ply"),
                                  "--frames 0 -o " + q(dir / "f.stl"), "-o " + q(dir / "f.obj")}) {
    const ToolRun r = run_tool("decode " + t3dv + " " + args + " -q");
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
  }
  EXPECT_TRUE(fs::is_empty(dir));
  const ToolRun one = run_tool("decode " + t3dv + " --frames 2 -o " + q(dir / "f.ply") + " -q");
  EXPECT_EQ(one.code, 0) << one.err;
  EXPECT_TRUE(fs::is_regular_file(dir / "f.ply"));
}

TEST(CliSafety, AFailedSynthLeavesNothing) {
  const fs::path dir = test::scratch_dir("t3dv_cli_synth");
  write_all(dir / "script.txt", "walk 1\nno_such_action 1\n");
  const ToolRun r =
      run_tool("synth -o " + q(dir / "cap") + " --frames 3 --triangles 600 --script " +
               q(dir / "script.txt") + " -q");
  EXPECT_NE(r.code, 0) << r.err;
  EXPECT_EQ(snapshot(dir).size(), 1u) << "synth left files behind";
  // A script the capture would overwrite is refused.
  fs::create_directories(dir / "cap2");
  write_all(dir / "cap2" / "labels.json", "walk 1\n");
  const ToolRun s =
      run_tool("synth -o " + q(dir / "cap2") + " --frames 3 --triangles 600 --script " +
               q(dir / "cap2" / "labels.json") + " -q");
  EXPECT_EQ(s.code, 2) << s.err;
  EXPECT_EQ(read_all(dir / "cap2" / "labels.json"), "walk 1\n");
}

}  // namespace
}  // namespace t3dv
