// t3dv verify IN.t3dv: full validation (framing and index at open, then every payload, record and
// file checksum and the payload-level cross-references). Exit 0 "OK ...", or 1 with the first
// error: chunk type, byte offset and what is wrong.
#include <cstdio>

#include "cli.h"
#include "t3dv/container.h"

namespace t3dv::cli {
namespace {

CommandRegistration reg("verify", [](CLI::App& root, const CommonOptions&) {
  auto* sub = root.add_subcommand(
      "verify", "Check every chunk, checksum and cross-reference of a .t3dv file");
  auto input = std::make_shared<std::string>();
  sub->add_option("input", *input, "the .t3dv file")->required();
  return [input]() -> int {
    auto opened = ContainerReader::open(*input);
    if (!opened.ok()) return fail("verify", opened.status());
    const Status s = opened->verify();
    if (!s.ok()) return fail("verify", s);
    std::printf(
        "OK %s: t3dv %u.%u, %zu chunks, %u frames, %llu bytes; every checksum and "
        "cross-reference verified\n",
        input->c_str(), unsigned(opened->header().version_major),
        unsigned(opened->header().version_minor), opened->chunks().size(),
        opened->header().frame_count, static_cast<unsigned long long>(opened->file_bytes()));
    return kExitOk;
  };
});

}  // namespace
}  // namespace t3dv::cli
