// t3dv verify IN.t3dv: full validation — framing and index at open, every payload, record and
// file checksum and the payload-level cross-references, then the content: every keyframe's
// Draco bitstreams and skin binding, every frame's transform and residual records, by decoding
// every frame as a player would, plus the dictionary and skim chunks when present. Exit 0
// "OK ...", or 1 with the first error: chunk type or frame, byte offset and what is wrong.
#include <cstdio>

#include "cli.h"
#include "t3dv/container.h"
#include "t3dv/decoder.h"
#include "t3dv/stored_dictionary.h"

namespace t3dv::cli {
namespace {

CommandRegistration reg("verify", [](CLI::App& root, const CommonOptions& common) {
  auto* sub = root.add_subcommand(
      "verify", "Check every chunk, checksum, cross-reference and frame of a .t3dv file");
  auto input = std::make_shared<std::string>();
  auto framing = std::make_shared<bool>(false);
  sub->add_option("input", *input, "the .t3dv file")->required();
  sub->add_flag("--framing", *framing,
                "check the container layer only (checksums, index, cross-references), not the "
                "codec payloads and frames");
  return [input, framing, &common]() -> int {
    auto opened = ContainerReader::open(*input);
    if (!opened.ok()) return fail("verify", opened.status());
    const Status s = opened->verify();
    if (!s.ok()) return fail("verify", s);
    if (*framing) {
      std::printf(
          "OK %s: t3dv %u.%u, %zu chunks, %u frames, %llu bytes; every checksum and "
          "cross-reference verified (framing only)\n",
          input->c_str(), unsigned(opened->header().version_major),
          unsigned(opened->header().version_minor), opened->chunks().size(),
          opened->header().frame_count, static_cast<unsigned long long>(opened->file_bytes()));
      return kExitOk;
    }
    if (opened->find_chunk(format::kChunkDictionary) != format::kNone) {
      auto d = read_stored_dictionary(*opened);
      if (!d.ok()) return fail("verify", d.status().with_context(*input));
    }
    if (opened->find_chunk(format::kChunkSkim) != format::kNone) {
      auto k = read_stored_skims(*opened, opened->header().frame_count);
      if (!k.ok()) return fail("verify", k.status().with_context(*input));
    }
    auto dec = Decoder::open(*input);
    if (!dec.ok()) return fail("verify", dec.status());
    Progress progress("verify", dec->frame_count(), common.quiet);
    DecodedFrame frame;
    for (std::uint32_t f = 0; f < dec->frame_count(); ++f) {
      const Status d = dec->decode(FrameIndex(f), frame, false);
      if (!d.ok()) return fail("verify", d.with_context(*input));
      progress.advance();
    }
    progress.finish();
    std::printf(
        "OK %s: t3dv %u.%u, %zu chunks, %u frames, %llu bytes; every checksum, "
        "cross-reference and frame verified\n",
        input->c_str(), unsigned(opened->header().version_major),
        unsigned(opened->header().version_minor), opened->chunks().size(),
        opened->header().frame_count, static_cast<unsigned long long>(opened->file_bytes()));
    return kExitOk;
  };
});

}  // namespace
}  // namespace t3dv::cli
