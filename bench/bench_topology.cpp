// bench_topology: μ + aMRG per frame on default sample frames (≈30k triangles) beside Draco's
// encode of the same frame (11-bit positions, compression level 7, i.e. speed 3), SIM per pair
// at R = 4 and R = 5, and capture analysis throughput with 1 and 2 threads. Single-threaded
// figures are thread CPU time medians (the machine is shared); wall time is printed beside.
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "t3dv/internal/analysis_file.h"
#include "t3dv/internal/keyframe_codec.h"
#include "t3dv/internal/synth.h"
#include "t3dv/internal/topology.h"
#include "t3dv/io.h"

namespace {

double cpu_ms() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}
double wall_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0 : v[v.size() / 2];
}

// --classes FILE.t3da LABELS.json: what the dictionary's leader rule makes of a capture's SIM,
// scored against the synth labels (read here only, to score; never by the analysis).
// Holds are runs of a held action's frames after their 10-frame (0.4 s) blend-in.
std::vector<std::string> read_labels(const std::string& path) {
  std::vector<std::string> out;
  auto bytes = t3dv::read_file_bytes(path);
  if (!bytes.ok()) return out;
  std::string s(bytes->begin(), bytes->end());
  s = s.substr(0, s.find("\"actions\""));  // the per-frame labels only
  const std::string key = "\"label\":\"";
  for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key, at)) {
    at += key.size();
    const std::size_t end = s.find('"', at);
    out.push_back(s.substr(at, end - at));
  }
  return out;
}

int classes_mode(const std::string& t3da, const std::string& labels_path) {
  using namespace t3dv;
  auto file = read_analysis(t3da);
  if (!file.ok()) {
    std::fprintf(stderr, "bench_topology: %s\n", file.status().to_string().c_str());
    return 1;
  }
  const std::vector<std::string> labels = read_labels(labels_path);
  const std::size_t n = file->frames.size();
  if (labels.size() != n) {
    std::fprintf(stderr, "bench_topology: %zu labels for %zu frames\n", labels.size(), n);
    return 1;
  }
  auto g = [&](std::size_t i) -> const ReebGraph& { return file->frames[i].graph; };
  // Holds.
  const std::vector<std::string> held = {"stand", "hands_on_hips", "hands_joined"};
  std::vector<std::pair<std::size_t, std::size_t>> holds;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j < n && labels[j] == labels[i]) ++j;
    if (std::find(held.begin(), held.end(), labels[i]) != held.end() && j > i + 14) {
      holds.push_back({i + 10, j});
    }
    i = j;
  }
  std::vector<double> within;
  for (auto [b, e] : holds) {
    double worst = 0;
    std::size_t wi = 0, wj = 0;
    for (std::size_t i = b; i < e; ++i) {
      for (std::size_t j = i + 1; j < e; ++j) {
        within.push_back(reeb_dissimilarity(g(i), g(j)));
        if (within.back() > worst) worst = within.back(), wi = i, wj = j;
      }
    }
    std::printf("  hold %s [%zu, %zu): max %.4f (%zu, %zu)\n", labels[b].c_str(), b, e, worst, wi,
                wj);
  }
  std::sort(within.begin(), within.end());
  auto q = [&](double p) {
    return within.empty() ? 0 : within[std::size_t(p * double(within.size() - 1))];
  };
  std::printf("holds: %zu runs, %zu pairs: median %.4f p95 %.4f max %.4f\n", holds.size(),
              within.size(), q(0.5), q(0.95), q(1.0));
  for (std::size_t x = 0; x < holds.size(); ++x) {
    for (std::size_t y = x + 1; y < holds.size(); ++y) {
      if (labels[holds[x].first] == labels[holds[y].first]) continue;
      double least = 1;
      for (std::size_t i = holds[x].first; i < holds[x].second; i += 3) {
        for (std::size_t j = holds[y].first; j < holds[y].second; j += 3) {
          least = std::min(least, reeb_dissimilarity(g(i), g(j)));
        }
      }
      std::printf("  hold %s@%zu vs %s@%zu: min %.3f\n", labels[holds[x].first].c_str(),
                  holds[x].first, labels[holds[y].first].c_str(), holds[y].first, least);
    }
  }
  // The lower bound against SIM on evenly spaced pairs (a property: never above).
  {
    std::size_t pairs = 0, above = 0;
    double lb_us = 0, sim_us = 0, gap = 0;
    const std::size_t step = std::max<std::size_t>(1, n / 120);
    for (std::size_t i = 0; i < n; i += step) {
      for (std::size_t j = i + step; j < n; j += step) {
        const double t0 = cpu_ms();
        const double lb = reeb_dissimilarity_lower_bound(g(i), g(j));
        const double t1 = cpu_ms();
        const double d = reeb_dissimilarity(g(i), g(j));
        lb_us += (t1 - t0) * 1e3;
        sim_us += (cpu_ms() - t1) * 1e3;
        above += lb > d;
        gap += d - lb;
        ++pairs;
      }
    }
    std::printf(
        "lower bound: %zu pairs, %zu above SIM, mean SIM - bound %.4f, %.2f us vs SIM %.2f us\n",
        pairs, above, gap / double(pairs), lb_us / double(pairs), sim_us / double(pairs));
  }
  // Leader rule at several tau: frame t joins the earliest class whose leader is < tau away.
  std::vector<std::vector<double>> cache(n);
  for (double tau : {0.03, 0.05, 0.07, 0.08, 0.09, 0.1, 0.11, 0.125, 0.15, 0.2, 0.3}) {
    std::vector<std::size_t> leaders, cls(n);
    std::size_t tried = 0, pruned = 0;
    const double t0 = cpu_ms();
    for (std::size_t t = 0; t < n; ++t) {
      std::size_t c = 0;
      for (; c < leaders.size(); ++c) {
        ++tried;
        if (reeb_dissimilarity_lower_bound(g(leaders[c]), g(t)) >= tau) {
          ++pruned;  // exact: the bound proves dissimilarity >= tau
          continue;
        }
        if (reeb_dissimilarity(g(leaders[c]), g(t)) < tau) break;
      }
      if (c == leaders.size()) leaders.push_back(t);
      cls[t] = c;
    }
    const double ms = cpu_ms() - t0;
    std::size_t majority = 0;
    for (std::size_t c = 0; c < leaders.size(); ++c) {
      std::vector<std::pair<std::string, int>> count;
      for (std::size_t t = 0; t < n; ++t) {
        if (cls[t] != c) continue;
        auto it =
            std::find_if(count.begin(), count.end(), [&](auto& p) { return p.first == labels[t]; });
        if (it == count.end())
          count.push_back({labels[t], 1});
        else
          ++it->second;
      }
      int best = 0;
      for (auto& p : count) best = std::max(best, p.second);
      majority += std::size_t(best);
    }
    // A held pose should be one class: count the classes its frames fall in.
    std::string split;
    for (auto [b, e] : holds) {
      std::vector<std::size_t> seen;
      for (std::size_t t = b; t < e; ++t) {
        if (std::find(seen.begin(), seen.end(), cls[t]) == seen.end()) seen.push_back(cls[t]);
      }
      // Two appends, not " " + to_string(): GCC 12 warns falsely (-Wrestrict) on the latter.
      split += ' ';
      split += std::to_string(seen.size());
    }
    std::printf(
        "tau %.3f: %zu classes, mean size %.1f, purity %.3f, classes per hold%s, "
        "lower bound prunes %.1f%% of %zu comparisons (%.0f ms)\n",
        tau, leaders.size(), double(n) / double(leaders.size()), double(majority) / double(n),
        split.c_str(), tried ? 100.0 * double(pruned) / double(tried) : 0.0, tried, ms);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace t3dv;
  if (argc == 4 && std::string(argv[1]) == "--classes") return classes_mode(argv[2], argv[3]);
  if (argc == 5 && std::string(argv[1]) == "--pair") {
    auto file = read_analysis(argv[2]);
    if (!file.ok()) return 1;
    const SimResult r = compare_reeb_graphs(file->frames[std::size_t(std::atoi(argv[3]))].graph,
                                            file->frames[std::size_t(std::atoi(argv[4]))].graph);
    std::printf("dissimilarity %.4f raw %.4f levels", r.dissimilarity, r.raw);
    for (double l : r.levels) std::printf(" %.4f", l);
    std::printf("\n");
    return 0;
  }
  const int frames = argc > 1 ? std::atoi(argv[1]) : 12;
  SynthOptions so;
  so.frames = 750;
  so.triangles = 30000;
  auto capture = SynthCapture::create(so);
  if (!capture.ok()) {
    std::fprintf(stderr, "bench_topology: %s\n", capture.status().to_string().c_str());
    return 1;
  }
  std::vector<Mesh> meshes;
  for (int i = 0; i < frames; ++i) {
    auto f = capture->frame(FrameIndex(std::uint32_t(i * 750 / frames)));
    if (!f.ok()) return 1;
    meshes.push_back(std::move(f->mesh));
  }
  std::size_t tris = 0;
  for (const Mesh& m : meshes) tris += m.triangle_count();
  std::printf("bench_topology: %d sample frames, mean %zu triangles\n", frames,
              tris / meshes.size());

  // 1. μ + aMRG vs Draco, per frame, 3 runs each.
  std::vector<double> mu_ms, reeb_ms, total_ms, total_wall, draco_ms;
  std::vector<ReebGraph> g4, g5;
  KeyframeEncodeOptions ko;
  ko.position_bits = 11;
  ko.uv_bits = 12;  // as in earlier results
  ko.compression_level = 7;
  for (const Mesh& m : meshes) {
    for (int run = 0; run < 3; ++run) {
      const double w0 = wall_ms(), t0 = cpu_ms();
      auto mf = compute_morse_function(m);
      const double t1 = cpu_ms();
      auto g = build_reeb_graph(m, *mf);
      const double t2 = cpu_ms(), w2 = wall_ms();
      mu_ms.push_back(t1 - t0);
      reeb_ms.push_back(t2 - t1);
      total_ms.push_back(t2 - t0);
      total_wall.push_back(w2 - w0);
      const double d0 = cpu_ms();
      auto bytes = encode_keyframe_mesh(m, ko);
      draco_ms.push_back(cpu_ms() - d0);
      if (!bytes.ok() || !g.ok()) {
        std::fprintf(stderr, "bench_topology: %s\n",
                     (bytes.ok() ? g.status() : bytes.status()).to_string().c_str());
        return 1;
      }
      if (run == 0) {
        g4.push_back(std::move(g).value());
        TopologyOptions o5;
        o5.levels = 5;
        g5.push_back(build_reeb_graph(m, *mf, o5).value());
      }
    }
  }
  const double total = median(total_ms), draco = median(draco_ms);
  std::printf(
      "mu + aMRG per frame (R=4): %.2f ms CPU median (mu %.2f, aMRG %.2f; wall %.2f) | "
      "Draco encode (qp 11, cl 7): %.2f ms | ratio analysis/Draco %.2f | target <= 30 ms\n",
      total, median(mu_ms), median(reeb_ms), median(total_wall), draco, total / draco);

  // 2. SIM per pair (all ordered pairs, repeated).
  for (int R : {4, 5}) {
    const auto& gs = R == 4 ? g4 : g5;
    std::vector<double> per_pair;
    double sink = 0;
    std::size_t nodes = 0;
    for (const ReebGraph& g : gs) nodes += g.nodes.size();
    for (int rep = 0; rep < 7; ++rep) {
      const double t0 = cpu_ms();
      std::size_t pairs = 0;
      for (int k = 0; k < 20; ++k) {
        for (const ReebGraph& a : gs) {
          for (const ReebGraph& b : gs) {
            sink += reeb_dissimilarity(a, b);
            ++pairs;
          }
        }
      }
      per_pair.push_back((cpu_ms() - t0) * 1e3 / double(pairs));
    }
    std::printf("SIM per pair at R=%d: %.2f us CPU median (%.0f nodes per graph; target %s) [%g]\n",
                R, median(per_pair), double(nodes) / double(gs.size()),
                R == 4 ? "<= 20 us" : "<= 60 us", sink > 0 ? 1.0 : 0.0);
  }

  // 3. Capture analysis throughput (OBJ read + analysis) with -j1 and -j2.
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "t3dv_bench_topology";
  fs::remove_all(dir);
  fs::create_directories(dir);
  Capture cap;
  cap.source = dir.string();
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05zu.obj", i);
    const std::string p = (dir / name).string();
    Mesh untextured = meshes[i];  // the atlas is not written: drop the texture reference
    for (Material& m : untextured.materials) m.texture.clear();
    const Status w = write_obj(untextured, p);
    if (!w.ok()) {
      std::fprintf(stderr, "bench_topology: %s\n", w.to_string().c_str());
      return 1;
    }
    cap.frame_paths.push_back(p);
  }
  for (int threads : {1, 2}) {
    CaptureAnalysisOptions o;
    o.threads = threads;
    const double w0 = wall_ms();
    auto a = analyze_capture(cap, o);
    const double w = wall_ms() - w0;
    if (!a.ok()) {
      std::fprintf(stderr, "bench_topology: %s\n", a.status().to_string().c_str());
      return 1;
    }
    std::printf(
        "capture analysis -j%d: %.1f frames/s wall (%.1f ms per frame, OBJ parsing included)\n",
        threads, 1e3 * double(meshes.size()) / w, w / double(meshes.size()));
  }
  fs::remove_all(dir);
  return 0;
}
