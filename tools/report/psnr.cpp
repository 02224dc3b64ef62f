// Sampled per-frame PSNR (psnr.h).
#include "psnr.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <optional>

#include "t3dv/decoder.h"
#include "t3dv/io.h"
#include "t3dv/quality.h"

namespace t3dv::report {

Result<std::vector<FramePsnr>> sampled_psnr(const std::string& path,
                                            const std::vector<std::string>& reference_frames,
                                            const std::vector<std::uint32_t>& picks,
                                            const std::function<void()>& on_frame) {
  std::vector<FramePsnr> out(picks.size());
  std::vector<Status> errors(picks.size());
  tbb::enumerable_thread_specific<std::optional<Result<Decoder>>> decoders;
  tbb::enumerable_thread_specific<DecodedFrame> frames;
  tbb::parallel_for(std::size_t(0), picks.size(), [&](std::size_t k) {
    auto& slot = decoders.local();
    if (!slot) slot.emplace(Decoder::open(path));
    const std::uint32_t f = picks[k];
    auto measure = [&]() -> Status {
      if (!slot->ok()) return slot->status();
      DecodedFrame& frame = frames.local();
      const Status d = slot->value().decode(FrameIndex(f), frame, /*normals=*/false);
      if (!d.ok()) return d.with_context(path + ": frame " + std::to_string(f));
      T3DV_ASSIGN_OR_RETURN(Mesh ref, read_mesh(reference_frames[f]));
      auto m = compare_meshes(ref, frame.to_mesh());
      if (!m.ok()) {
        return m.status().with_context(reference_frames[f] + " vs " + path + " frame " +
                                       std::to_string(f));
      }
      out[k] = {f, m->psnr_db, m->rms_mm, m->hausdorff_mm};
      return {};
    };
    errors[k] = measure();
    if (on_frame) on_frame();
  });
  for (const Status& s : errors) {
    if (!s.ok()) return s;
  }
  return out;
}

}  // namespace t3dv::report
