// t3dv sim A B [--json]: the dissimilarity of two frames in [0,1], with the per-level
// contributions and the finest-level matched node pairs.
// t3dv sim --matrix CAPTURE|FILE.t3da -o M.png [--max-frames N]: the similarity-matrix heat
// map (dark = similar, as in the paper's Figure 4), frames sampled evenly beyond N.
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "report/heatmap.h"
#include "t3dv/internal/analysis_file.h"

namespace t3dv::cli {
namespace {

struct SimOptions {
  std::string a, b;
  std::string matrix;
  std::string output;
  int max_frames = 500;
  int levels = kDefaultReebLevels;
  bool json = false;
};

bool is_analysis_path(const std::string& p) {
  return p.size() > 5 && p.compare(p.size() - 5, 5, ".t3da") == 0;
}

Result<ReebGraph> graph_of(const std::string& path, int levels) {
  T3DV_ASSIGN_OR_RETURN(Mesh mesh, read_mesh(path));
  TopologyOptions o;
  o.levels = levels;
  auto g = analyze_mesh(mesh, o);
  if (!g.ok()) return g.status().with_context(path);
  return g;
}

int run_pair(const SimOptions& o) {
  auto a = graph_of(o.a, o.levels);
  if (!a.ok()) return fail("sim", a.status());
  auto b = graph_of(o.b, o.levels);
  if (!b.ok()) return fail("sim", b.status());
  const SimResult r = compare_reeb_graphs(*a, *b);
  if (o.json) {
    nlohmann::json j;
    j["dissimilarity"] = r.dissimilarity;
    j["raw_dissimilarity"] = r.raw;
    j["levels"] = r.levels;
    nlohmann::json pairs = nlohmann::json::array();
    for (const SimPair& p : r.pairs) {
      const ReebNode& na = a->node(p.a);
      const ReebNode& nb = b->node(p.b);
      pairs.push_back({{"a", p.a.value()},
                       {"b", p.b.value()},
                       {"similarity", p.similarity},
                       {"interval", na.interval},
                       {"a_component", na.component},
                       {"b_component", nb.component}});
    }
    j["pairs"] = pairs;
    j["nodes_a"] = a->node_count(a->levels);
    j["nodes_b"] = b->node_count(b->levels);
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("dissimilarity %.6f (raw %.6f)\n", r.dissimilarity, r.raw);
    for (std::size_t l = 0; l < r.levels.size(); ++l)
      std::printf("  level %zu similarity %.6f\n", l, r.levels[l]);
    std::printf("  %zu finest-level pairs (%zu and %zu nodes)\n", r.pairs.size(),
                a->node_count(a->levels), b->node_count(b->levels));
  }
  return kExitOk;
}

int run_matrix(const SimOptions& o, const CommonOptions& common) {
  if (o.output.empty() || o.max_frames < 1) {
    std::fprintf(stderr, "t3dv sim: --matrix needs -o M.png and --max-frames >= 1\n");
    return kExitUsage;
  }
  if (const int code = check_output_paths("sim", o.output, {o.matrix}); code != kExitOk)
    return code;
  AnalysisFile file;
  if (is_analysis_path(o.matrix)) {
    auto f = read_analysis(o.matrix);
    if (!f.ok()) return fail("sim", f.status());
    file = std::move(f).value();
  } else {
    auto capture = open_capture(o.matrix, common.fps);
    if (!capture.ok()) return fail("sim", capture.status());
    CaptureAnalysisOptions opts;
    opts.topology.levels = o.levels;
    opts.threads = common.threads;
    Progress progress("analyze", capture->frame_paths.size(), common.quiet);
    opts.on_frame = [&progress] { progress.advance(); };
    auto f = analyze_capture(*capture, opts);
    progress.finish();
    if (!f.ok()) return fail("sim", f.status());
    file = std::move(f).value();
  }
  const std::size_t total = file.frames.size();
  if (total == 0) return fail("sim", invalid_argument(o.matrix + ": no frames"));
  const std::size_t n = std::min<std::size_t>(total, std::size_t(o.max_frames));
  std::vector<std::size_t> pick(n);
  for (std::size_t k = 0; k < n; ++k) pick[k] = k * total / n;  // evenly spaced samples
  std::vector<double> d(n * n, 0.0);
  const int threads = common.threads > 0 ? common.threads : int(tbb::info::default_concurrency());
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const double v = reeb_dissimilarity(file.frames[pick[i]].graph, file.frames[pick[j]].graph);
      d[i * n + j] = d[j * n + i] = v;
    }
  });
  Image img;
  img.width = img.height = int(n);
  img.channels = 3;
  img.pixels.resize(n * n * 3);
  for (std::size_t k = 0; k < n * n; ++k) report::heat_ramp(std::sqrt(d[k]), &img.pixels[k * 3]);
  const Status s = write_image(img, o.output);
  if (!s.ok()) return fail("sim", s);
  std::size_t below = 0;
  for (std::size_t k = 0; k < n * n; ++k) below += d[k] < 0.1;
  if (!common.quiet) {
    std::printf("%s: %zu x %zu frames (of %zu), %.1f%% of pairs below tau = 0.1\n",
                o.output.c_str(), n, n, total, 100.0 * double(below) / double(n * n));
  }
  return kExitOk;
}

CommandRegistration reg("sim", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand("sim",
                                  "Dissimilarity of two frames in [0,1] with matched node pairs, "
                                  "or the similarity-matrix heat map");
  auto opts = std::make_shared<SimOptions>();
  sub->add_option("a", opts->a, "first mesh");
  sub->add_option("b", opts->b, "second mesh");
  sub->add_option("--matrix", opts->matrix, "capture or .t3da whose similarity matrix to draw");
  sub->add_option("-o,--output", opts->output, "the heat map image (.png) for --matrix");
  sub->add_option("--max-frames", opts->max_frames,
                  "frames sampled evenly beyond this (default 500)")
      ->check(check::integer(1, 1'000'000));
  sub->add_option("--levels", opts->levels, "finest Reeb graph level R when analysing meshes")
      ->check(check::integer(kMinReebLevels, kMaxReebLevels));
  sub->add_flag("--json", opts->json, "print JSON (keys: dissimilarity, levels, pairs)");
  return [opts, &common, sub]() -> int {
    if (!opts->matrix.empty()) {
      if (!opts->a.empty()) {
        std::fprintf(stderr, "t3dv sim: give either two meshes or --matrix\n%s",
                     sub->help().c_str());
        return kExitUsage;
      }
      return run_matrix(*opts, common);
    }
    if (opts->a.empty() || opts->b.empty()) {
      std::fprintf(stderr, "t3dv sim: two meshes (A B) or --matrix are required\n%s",
                   sub->help().c_str());
      return kExitUsage;
    }
    return run_pair(*opts);
  };
});

}  // namespace
}  // namespace t3dv::cli
