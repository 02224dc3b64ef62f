// t3dv report IN.t3dv -o report.html [--reference CAPTURE]: one self-contained HTML page (inline
// SVG and data-URI PNGs, no external references) describing a .t3dv — the class timeline, the
// Markov graph (Graphviz dot), the similarity matrix (stored class leaders, or sampled frames of
// the reference capture), keyframe thumbnails (software rasteriser), per-frame PSNR (with
// --reference) and bytes plots, the skim levels and the chunk sizes. The figures are built in
// tools/report/; this file gathers the inputs, checks them and writes the page atomically.
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "cli.h"
#include "model.h"
#include "report/heatmap.h"
#include "report/html.h"
#include "report/psnr.h"
#include "report/sections.h"
#include "report/thumbnails.h"
#include "t3dv/container.h"
#include "t3dv/io.h"

namespace t3dv::cli {
namespace {

struct ReportOptions {
  std::string input;
  std::string output;
  std::string reference;
  std::string player;  // the web player page to link to (--player), or empty
  int max_matrix = 500;
  int max_psnr_frames = 200;
  int max_thumbnails = 64;
};

/// RFC 3986 percent-encoding of everything but the unreserved characters and '/'.
std::string percent_encoded(const std::string& text) {
  static const char* kHex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : text) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~' || c == '/') {
      out += char(c);
    } else {
      out += '%';
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  return out;
}

/// The player link: --player as given when it already names its ?src=, else the page with the
/// input's path relative to the report's directory (a player served beside the report and the
/// file opens it).
std::string player_link(const ReportOptions& o) {
  if (o.player.find("src=") != std::string::npos) return o.player;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path dir =
      o.output == "-" ? fs::current_path(ec) : fs::absolute(o.output, ec).parent_path();
  fs::path src = fs::relative(fs::absolute(o.input, ec), dir, ec);
  if (ec || src.empty()) src = o.input;
  return o.player + (o.player.find('?') == std::string::npos ? "?" : "&") +
         "src=" + percent_encoded(src.generic_string());
}

std::string summary_html(const ReportOptions& o, const ContainerReader& file, const Model& m) {
  using report::html_escape;
  const FileHeader& h = file.header();
  std::uint64_t texture_bytes = 0;
  for (const ChunkInfo& c : file.chunks()) {
    if (c.type == format::kChunkTexture) texture_bytes += c.payload_bytes;
  }
  const double seconds = h.fps() > 0 ? double(h.frame_count) / h.fps() : 0.0;
  std::string s = "<table>";
  auto row = [&](const std::string& k, const std::string& v) {
    s += "<tr><th class=\"l\">" + html_escape(k) + "</th><td class=\"l\">" + v + "</td></tr>";
  };
  row("file", "<code>" + html_escape(o.input) + "</code>");
  row("format", "t3dv " + std::to_string(h.version_major) + "." + std::to_string(h.version_minor));
  row("frames", std::to_string(h.frame_count) + " at " + report::fixed(h.fps(), 3) + " fps (" +
                    report::fixed(seconds, 1) + " s)");
  row("size", report::human_bytes(double(file.file_bytes())) + " (" +
                  std::to_string(file.file_bytes()) + " bytes; textures " +
                  report::human_bytes(double(texture_bytes)) + ")");
  row("dictionary", std::to_string(m.dict.class_count()) +
                        " classes at τ = " + report::fixed(m.dict.tau, 3) + ", " +
                        std::to_string(m.dict.cycles.cycles.size()) + " cycles");
  row("keyframes", std::to_string(file.keyframe_count()) + " (" +
                       std::to_string(file.texture_count()) + " textures)");
  if (!o.reference.empty()) row("reference", "<code>" + html_escape(o.reference) + "</code>");
  if (!o.player.empty())
    row("play", "<a href=\"" + html_escape(player_link(o)) + "\">open in the web player</a>");
  s += "</table>\n";
  return s;
}

int run(const ReportOptions& o, const CommonOptions& common) {
  const auto start = std::chrono::steady_clock::now();
  if (o.max_matrix < 2 || o.max_psnr_frames < 1 || o.max_thumbnails < 0) {
    std::fprintf(stderr,
                 "t3dv report: --max-matrix >= 2, --max-psnr-frames >= 1 and "
                 "--max-thumbnails >= 0 are required\n");
    return kExitUsage;
  }
  if (const int code = check_output_paths("report", o.output, {o.input, o.reference});
      code != kExitOk)
    return code;
  auto opened = ContainerReader::open(o.input);
  if (!opened.ok()) return fail("report", opened.status());  // names the file
  const ContainerReader& file = *opened;
  ModelOptions mo;
  mo.fps = common.fps;
  auto model = load_model(o.input, mo);
  if (!model.ok()) return fail("report", model.status());
  const Dictionary& dict = model->dict;
  const std::uint32_t frames = file.header().frame_count;

  std::optional<Capture> capture;
  if (!o.reference.empty()) {
    auto c = open_capture(o.reference, common.fps);
    if (!c.ok()) return fail("report", c.status().with_context("--reference " + o.reference));
    if (c->frame_paths.size() != frames) {
      return fail("report",
                  invalid_argument("--reference " + o.reference + " has " +
                                   std::to_string(c->frame_paths.size()) + " frames but " +
                                   o.input + " has " + std::to_string(frames)));
    }
    capture = std::move(c).value();
  }
  const int threads = common.threads > 0 ? common.threads : int(tbb::info::default_concurrency());
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(threads));

  std::vector<report::Section> sections;
  sections.push_back(report::timeline_section(dict));
  auto graph = report::markov_section(dict);
  if (!graph.ok()) return fail("report", graph.status().with_context("Markov graph"));
  sections.push_back(std::move(graph).value());

  // Similarity matrix: sampled reference frames analysed now, else the stored class leaders.
  report::HeatMap heat;
  std::string heat_what;
  if (capture) {
    const auto picks = report::even_sample(frames, std::size_t(o.max_matrix));
    TopologyOptions topo;
    topo.levels = model->levels;
    Progress analyse("analyse", picks.size(), common.quiet);
    auto graphs =
        report::analyse_frames(capture->frame_paths, picks, topo, [&] { analyse.advance(); });
    analyse.finish();
    if (!graphs.ok()) return fail("report", graphs.status());
    std::vector<const ReebGraph*> ptrs;
    for (const ReebGraph& g : *graphs) ptrs.push_back(&g);
    Progress sim("similarity", ptrs.size(), common.quiet);
    auto h = report::sim_heat_map(ptrs, ptrs.size(), dict.tau, [&] { sim.advance(); });
    sim.finish();
    if (!h.ok()) return fail("report", h.status());
    heat = std::move(h).value();
    // The matrix's items are the sampled frames themselves.
    heat.picks = picks;
    heat.total = frames;
    heat_what = "frames of the reference capture";
  } else {
    std::vector<const ReebGraph*> ptrs;
    for (const ReebGraph& g : model->leader_graphs) ptrs.push_back(&g);
    Progress sim("similarity", std::min<std::size_t>(ptrs.size(), std::size_t(o.max_matrix)),
                 common.quiet);
    auto h =
        report::sim_heat_map(ptrs, std::size_t(o.max_matrix), dict.tau, [&] { sim.advance(); });
    sim.finish();
    if (!h.ok()) return fail("report", h.status().with_context(o.input + ": class leaders"));
    heat = std::move(h).value();
    heat_what = "the stored leader descriptors of the classes (class × class)";
  }
  auto heat_section = report::heat_map_section(heat, heat_what, dict.tau);
  if (!heat_section.ok()) return fail("report", heat_section.status());
  sections.push_back(std::move(heat_section).value());

  const std::size_t thumb_count =
      std::min<std::size_t>(std::size_t(o.max_thumbnails), file.keyframe_count());
  Progress thumbs_progress("thumbnails", thumb_count, common.quiet);
  auto thumbs = report::render_thumbnails(o.input, file, std::size_t(o.max_thumbnails), 160,
                                          [&] { thumbs_progress.advance(); });
  thumbs_progress.finish();
  if (!thumbs.ok()) return fail("report", thumbs.status());
  sections.push_back(report::thumbnails_section(*thumbs, file.keyframe_count()));

  std::vector<report::FramePsnr> psnr;
  std::string note;
  if (capture) {
    const auto picks = report::even_sample(frames, std::size_t(o.max_psnr_frames));
    note = picks.size() < frames
               ? std::to_string(picks.size()) + " of " + std::to_string(frames) +
                     " frames, sampled evenly (frame ⌊k·" + std::to_string(frames) + "/" +
                     std::to_string(picks.size()) + "⌋)."
               : "Every frame.";
    Progress progress("psnr", picks.size(), common.quiet);
    auto p =
        report::sampled_psnr(o.input, capture->frame_paths, picks, [&] { progress.advance(); });
    progress.finish();
    if (!p.ok()) return fail("report", p.status());
    psnr = std::move(p).value();
  }
  sections.push_back(report::per_frame_section(file, psnr, o.reference, note));
  sections.push_back(report::skim_section(model->skims, frames, dict.fps, model->skims_missing));
  sections.push_back(report::chunks_section(file));

  const std::string page =
      report::render_page("t3dv report: " + o.input, summary_html(o, file, *model), sections);
  if (Status s = write_text_output(o.output, page); !s.ok()) return fail("report", s);
  if (!common.quiet && !o.output.empty() && o.output != "-") {
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(
        stderr, "%s: %s, %zu sections, %zu keyframe thumbnails%s in %.1f s\n", o.output.c_str(),
        report::human_bytes(double(page.size())).c_str(), sections.size(), thumbs->size(),
        capture ? (", PSNR of " + std::to_string(psnr.size()) + " frames").c_str() : "", secs);
  }
  return kExitOk;
}

CommandRegistration reg("report", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand(
      "report",
      "Write a self-contained HTML page: class timeline, Markov graph, similarity matrix, "
      "keyframe thumbnails, per-frame PSNR and bytes, skim levels, chunk sizes");
  auto opts = std::make_shared<ReportOptions>();
  sub->add_option("input", opts->input, "the .t3dv file")->required();
  sub->add_option("-o,--output", opts->output, "the HTML page to write ('-': stdout)")->required();
  sub->add_option("--reference", opts->reference,
                  "the capture the file was encoded from: PSNR plot and a frame × frame "
                  "similarity matrix");
  sub->add_option("--player", opts->player,
                  "link the summary to this web player page (build/<preset>/web/index.html, "
                  "served): URL?src=the file's path relative to the report, or URL as given "
                  "when it names its ?src=")
      ->check(check::non_empty());
  sub->add_option("--max-matrix", opts->max_matrix,
                  "similarity matrix items sampled evenly beyond this (default 500)")
      ->check(check::integer(2, 100'000));
  sub->add_option("--max-psnr-frames", opts->max_psnr_frames,
                  "PSNR frames sampled evenly beyond this (default 200)")
      ->check(check::integer(1, 1'000'000));
  sub->add_option("--max-thumbnails", opts->max_thumbnails,
                  "thumbnails of the most used keyframes (default 64)")
      ->check(check::integer(0, 4096));
  return [opts, &common]() -> int { return run(*opts, common); };
});

}  // namespace
}  // namespace t3dv::cli
