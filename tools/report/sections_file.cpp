// The file and quality sections of the report (sections.h): chunk sizes, per-frame bytes and
// PSNR, the heat map, the keyframe thumbnails.
#include <algorithm>
#include <cmath>
#include <map>

#include "sections.h"
#include "svg_plot.h"

namespace t3dv::report {
namespace {

// A chunk on disk: header, payload, padding to 8 bytes (spec/t3dv-format.md).
std::uint64_t chunk_total_bytes(const ChunkInfo& c) {
  return format::kChunkHeaderBytes + c.payload_bytes + ((8 - (c.payload_bytes & 7)) & 7);
}

constexpr std::uint32_t kMaxPlotPoints = 2000;

std::string frame_count_text(std::size_t n) {
  return std::to_string(n) + (n == 1 ? " frame" : " frames");
}

}  // namespace

Section chunks_section(const ContainerReader& file) {
  struct Group {
    std::uint32_t count = 0;
    std::uint64_t payload = 0;
    std::uint64_t total = 0;
    bool critical = false;
  };
  std::map<std::string, Group> groups;
  for (const ChunkInfo& c : file.chunks()) {
    Group& g = groups[format::type_name(c.type)];
    ++g.count;
    g.payload += c.payload_bytes;
    g.total += chunk_total_bytes(c);
    g.critical = format::is_critical(c.type);
  }
  std::vector<std::pair<std::string, Group>> rows(groups.begin(), groups.end());
  std::stable_sort(rows.begin(), rows.end(),
                   [](const auto& a, const auto& b) { return a.second.total > b.second.total; });
  const double file_bytes = double(file.file_bytes());
  std::string t =
      "<table><tr><th class=\"l\">type</th><th>chunks</th><th>payload bytes</th><th>bytes on "
      "disk</th><th>share of file</th><th class=\"l\">kind</th></tr>";
  std::vector<BarItem> bars;
  for (const auto& [type, g] : rows) {
    const double share = file_bytes > 0 ? 100.0 * double(g.total) / file_bytes : 0.0;
    t += "<tr><td class=\"l\"><code>" + html_escape(type) + "</code></td><td>" +
         std::to_string(g.count) + "</td><td>" + std::to_string(g.payload) + "</td><td>" +
         std::to_string(g.total) + "</td><td>" + fixed(share, 2) + " %</td><td class=\"l\">" +
         (g.critical ? "critical" : "ancillary") + "</td></tr>";
    bars.push_back({type, double(g.total), label_color(type),
                    human_bytes(double(g.total)) + " (" + fixed(share, 1) + " %)"});
  }
  t += "</table>";
  Section s{"chunks", "Chunk sizes", ""};
  s.body =
      "<p>Bytes by chunk type (headers and padding included in “bytes on disk”); the file "
      "has " +
      std::to_string(file.chunks().size()) + " chunks, " + human_bytes(file_bytes) + ".</p>\n" + t +
      "<figure>" + horizontal_bars(bars, "bytes on disk") +
      "<figcaption>Bytes on disk by chunk type.</figcaption></figure>";
  return s;
}

Section per_frame_section(const ContainerReader& file, const std::vector<FramePsnr>& psnr,
                          const std::string& reference, const std::string& sampled_note) {
  const std::uint32_t n = file.header().frame_count;
  Section s{"frames", "Per-frame quality and size", ""};
  if (!psnr.empty()) {
    LineSeries ser{"PSNR", "#d62728", {}, {}, psnr.size() <= 300};
    double sum = 0, lo = INFINITY;
    std::size_t finite = 0, identical = 0;
    for (const FramePsnr& p : psnr) {
      ser.x.push_back(double(p.frame));
      ser.y.push_back(p.psnr_db);
      if (std::isfinite(p.psnr_db)) {
        sum += p.psnr_db, ++finite, lo = std::min(lo, p.psnr_db);
      } else {
        ++identical;
      }
    }
    ser.name.clear();
    PlotOptions po;
    po.x_label = "frame";
    po.y_label = "PSNR (dB)";
    po.x_min = 0;
    po.x_max = n > 1 ? double(n - 1) : 1.0;
    s.body +=
        "<p>Conformance metric (spec/conformance.md: 5 mm voxel grid on the reference "
        "frame) of each decoded frame against <code>" +
        html_escape(reference) + "</code>. " + html_escape(sampled_note) + " Mean PSNR " +
        (finite ? fixed(sum / double(finite), 2) + " dB, min " + fixed(lo, 2) + " dB"
                : std::string("n/a")) +
        (identical ? "; " + frame_count_text(identical) +
                         " identical to the reference (infinite PSNR, not plotted)"
                   : std::string()) +
        ".</p>\n<figure>" + line_plot({ser}, po) +
        "<figcaption>PSNR per decoded frame.</figcaption></figure>\n";
  }
  LineSeries bytes{"", "#1f77b4", {}, {}, n <= 300};
  std::uint64_t total = 0, peak = 0;
  // Beyond kMaxPlotPoints frames, each point is the largest frame of a bucket (the plot is
  // ~1000 px wide; this keeps spikes visible and the page small).
  const std::uint32_t bucket =
      std::max<std::uint32_t>(1, (n + kMaxPlotPoints - 1) / kMaxPlotPoints);
  for (std::uint32_t t0 = 0; t0 < n; t0 += bucket) {
    std::uint64_t bucket_max = 0;
    for (std::uint32_t t = t0; t < n && t < t0 + bucket; ++t) {
      const FrameEntry e = file.frame(FrameIndex(t));
      std::uint64_t b = 0;
      for (const RecordRef& r : e.records) b += r.present() ? r.bytes : 0;
      total += b;
      peak = std::max(peak, b);
      bucket_max = std::max(bucket_max, b);
    }
    bytes.x.push_back(double(t0));
    bytes.y.push_back(double(bucket_max));
  }
  PlotOptions po;
  po.x_label = "frame";
  po.y_label = "record bytes";
  po.x_min = 0;
  po.x_max = n > 1 ? double(n - 1) : 1.0;
  po.y_min = 0;
  s.body +=
      "<p>Bytes of each frame's records (node transforms, residuals) from the frame index; "
      "keyframes and textures are shared and counted in the chunk table. Mean " +
      human_bytes(n ? double(total) / double(n) : 0.0) + " per frame, peak " +
      human_bytes(double(peak)) + "." +
      (bucket > 1 ? " Each point is the largest of " + std::to_string(bucket) + " frames." : "") +
      "</p>\n<figure>" + line_plot({bytes}, po) +
      "<figcaption>Record bytes per frame.</figcaption></figure>";
  return s;
}

Result<Section> heat_map_section(const HeatMap& map, const std::string& what, double tau) {
  T3DV_ASSIGN_OR_RETURN(std::string uri, png_data_uri(map.image));
  const std::size_t n = map.picks.size();
  Section s{"similarity", "Similarity matrix", ""};
  s.body = "<p>SIM dissimilarity (0 = same topology, dark) between " + html_escape(what) + ": " +
           std::to_string(n) + " × " + std::to_string(n) +
           (n < map.total ? " sampled evenly from " + std::to_string(map.total) : std::string()) +
           "; " + fixed(100.0 * map.below_tau, 1) + " % of pairs below τ = " + fixed(tau, 3) +
           ". Colour: √SIM on a black–purple–orange–yellow ramp.</p>\n<figure class=\"heat\">"
           "<img alt=\"similarity matrix\" src=\"" +
           uri +
           "\"><figcaption>Similarity matrix (rows and columns in increasing order; image "
           "scaled up without smoothing)"
           ".</figcaption></figure>";
  return s;
}

Section thumbnails_section(const std::vector<Thumbnail>& thumbs, std::uint32_t keyframe_count) {
  Section s{"keyframes", "Keyframes", ""};
  s.body = "<p>The " + std::to_string(thumbs.size()) + " most used of " +
           std::to_string(keyframe_count) +
           " keyframes (by frames using them), each drawn as the first frame that uses it: "
           "orthographic front view fitted to its bounding box, software z-buffer with Lambert "
           "shading and the embedded texture.</p>\n<div class=\"thumbs\">";
  for (const Thumbnail& t : thumbs) {
    s.body += "<figure><img width=\"160\" height=\"160\" alt=\"keyframe " +
              std::to_string(t.keyframe.value()) + "\" src=\"" + t.png_data_uri +
              "\"><figcaption>keyframe " + std::to_string(t.keyframe.value()) + "<br>" +
              frame_count_text(t.frames) + " · first " + std::to_string(t.first_frame.value()) +
              "<br>" + std::to_string(t.triangles) + " triangles" +
              (t.textured ? "" : " · untextured") + "</figcaption></figure>";
  }
  s.body += "</div>";
  return s;
}

}  // namespace t3dv::report
