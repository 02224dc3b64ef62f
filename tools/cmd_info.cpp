// t3dv info IN.t3dv [--json]: the file header, the chunk table (type, offset, bytes, share of the
// file), texture bytes and the dictionary summary. Opening validates the framing and the index;
// only the dict chunk's payload is read (for its class count).
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli.h"
#include "t3dv/container.h"

namespace t3dv::cli {
namespace {

struct InfoOptions {
  std::string input;
  bool json = false;
};

std::uint64_t chunk_total_bytes(const ChunkInfo& c) {
  return format::kChunkHeaderBytes + c.payload_bytes + ((8 - (c.payload_bytes & 7)) & 7);
}

int run_info(const InfoOptions& o) {
  auto opened = ContainerReader::open(o.input);
  if (!opened.ok()) return fail("info", opened.status());
  const ContainerReader& r = *opened;
  const FileHeader& h = r.header();
  std::uint64_t texture_bytes = 0;
  for (const ChunkInfo& c : r.chunks()) {
    if (c.type == format::kChunkTexture) texture_bytes += c.payload_bytes;
  }
  std::uint32_t class_count = 0;
  const std::uint32_t dict = r.find_chunk(format::kChunkDictionary);
  std::uint64_t dict_bytes = 0;
  if (dict != format::kNone) {
    auto payload = r.read_chunk(dict);
    if (!payload.ok()) return fail("info", payload.status());
    auto summary = parse_dictionary_summary(*payload);
    if (!summary.ok()) return fail("info", summary.status().with_context(o.input + ": dict chunk"));
    class_count = summary->class_count;
    dict_bytes = r.chunks()[dict].payload_bytes;
  }
  const std::uint32_t skim = r.find_chunk(format::kChunkSkim);
  const std::string version =
      std::to_string(h.version_major) + "." + std::to_string(h.version_minor);
  const bool faststart = (h.flags & format::kFileFlagFaststart) != 0;
  const double file = double(r.file_bytes());

  if (o.json) {
    nlohmann::json j;
    j["file"] = o.input;
    j["version"] = version;
    j["fps"] = h.fps();
    j["fps_num"] = h.fps_num;
    j["fps_den"] = h.fps_den;
    j["frame_count"] = h.frame_count;
    j["profile"] = h.profile;
    j["faststart"] = faststart;
    j["file_bytes"] = r.file_bytes();
    j["texture_bytes"] = texture_bytes;
    j["texture_count"] = r.texture_count();
    j["keyframe_count"] = r.keyframe_count();
    j["class_count"] = class_count;
    j["dictionary"] = dict != format::kNone;
    j["skim_tables"] = skim != format::kNone;
    j["record_slots"] = r.record_slots();
    nlohmann::json chunks = nlohmann::json::array();
    for (const ChunkInfo& c : r.chunks()) {
      chunks.push_back({{"type", format::type_name(c.type)},
                        {"offset", c.offset},
                        {"bytes", c.payload_bytes},
                        {"chunk_bytes", chunk_total_bytes(c)},
                        {"share", double(chunk_total_bytes(c)) / file},
                        {"critical", format::is_critical(c.type)},
                        {"known", c.known}});
    }
    j["chunks"] = chunks;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::printf("%s: t3dv %s, profile %s, %s layout\n", o.input.c_str(), version.c_str(),
              h.profile == format::kProfileBaseline ? "baseline" : "unknown",
              faststart ? "faststart" : "standard");
  std::printf("  %u frames at %u/%u fps (%.3f), %llu bytes\n", h.frame_count, h.fps_num, h.fps_den,
              h.fps(), static_cast<unsigned long long>(r.file_bytes()));
  std::printf("  keyframes: %u, textures: %u (%llu bytes, %.1f%% of the file)\n",
              r.keyframe_count(), r.texture_count(), static_cast<unsigned long long>(texture_bytes),
              100.0 * double(texture_bytes) / file);
  if (dict != format::kNone) {
    std::printf("  dictionary: %u classes (%llu bytes)\n", class_count,
                static_cast<unsigned long long>(dict_bytes));
  } else {
    std::printf("  dictionary: absent (describe, recognize and find need it)\n");
  }
  std::printf("  skim tables: %s\n",
              skim != format::kNone ? "present" : "absent (--skim needs them)");
  std::printf("  %-4s %-6s %14s %14s %7s\n", "#", "type", "offset", "bytes", "share");
  for (std::size_t i = 0; i < r.chunks().size(); ++i) {
    const ChunkInfo& c = r.chunks()[i];
    std::printf("  %-4zu %-6s %14llu %14llu %6.2f%%%s\n", i, format::type_name(c.type).c_str(),
                static_cast<unsigned long long>(c.offset),
                static_cast<unsigned long long>(c.payload_bytes),
                100.0 * double(chunk_total_bytes(c)) / file, c.known ? "" : "  (unknown, skipped)");
  }
  return kExitOk;
}

CommandRegistration reg("info", [](CLI::App& root, const CommonOptions&) {
  auto* sub = root.add_subcommand(
      "info", "Show a .t3dv file's header, chunks, sizes and dictionary summary");
  auto opts = std::make_shared<InfoOptions>();
  sub->add_option("input", opts->input, "the .t3dv file")->required();
  sub->add_flag("--json", opts->json,
                "print JSON (keys: version, fps, frame_count, file_bytes, "
                "texture_bytes, chunks, class_count, keyframe_count, ...)");
  return [opts]() -> int { return run_info(*opts); };
});

}  // namespace
}  // namespace t3dv::cli
