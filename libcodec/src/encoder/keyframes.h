// Keyframe side of the encoder: choosing each class's keyframe, its Draco bitstreams (one per
// submesh), the decoded canonical layout the decoder will see, its textures and skin binding.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "t3dv/container.h"
#include "t3dv/dictionary.h"
#include "t3dv/encoder.h"
#include "t3dv/internal/derived_keyframe.h"
#include "t3dv/internal/skinning.h"
#include "t3dv/internal/subdivision.h"
#include "t3dv/internal/topology.h"
#include "t3dv/mesh.h"

namespace t3dv::encoder_detail {

/// The embedded textures of a file, deduplicated by content.
class TextureTable {
 public:
  /// The TEXR ordinal of an image file (added on first use; identical bytes share one entry).
  /// Non-PNG/JPEG images are transcoded to PNG. Errors: the read errors, naming the file.
  Result<std::uint32_t> add(const std::string& path);
  const std::vector<std::vector<std::uint8_t>>& payloads() const { return payloads_; }
  std::uint64_t image_bytes() const { return image_bytes_; }

 private:
  std::vector<std::vector<std::uint8_t>> payloads_;  // TEXR payloads
  std::vector<std::uint64_t> hashes_;
  std::vector<std::string> paths_;
  std::vector<std::uint32_t> path_ordinal_;
  std::uint64_t image_bytes_ = 0;
};

/// One keyframe as the decoder will reconstruct it.
struct EncodedKeyframe {
  FrameIndex frame;                ///< the source frame
  std::vector<std::uint8_t> kfrm;  ///< KFRM payload
  std::vector<std::uint8_t> skin_payload;
  std::vector<Vec3f> rest;  ///< decoded vertices, submeshes concatenated
  std::vector<Triangle> triangles;
  std::vector<std::uint32_t> weld;
  SkinBinding skin;
  std::vector<std::uint32_t> sample;  ///< vertex subsample for interpolation-error checks
  std::vector<Vec3f> rest_normals;    ///< weld normals of `rest` (the fit's normal test)
  std::vector<std::vector<std::uint16_t>> adjacency;  ///< bone adjacency (finest Reeb edges)
  /// Per bone: up to 32 evenly spread vertices it dominates (scoring starting transforms).
  std::vector<std::vector<std::uint32_t>> bone_samples;
  /// The level-1 subdivision of the decoded connectivity (only when the encode may use it).
  std::shared_ptr<const SubdivisionTopology> subdivision;
  /// The frame whose Reeb graph the bones are the nodes of: `frame`, or for a derived keyframe
  /// its root coded keyframe's frame.
  FrameIndex bones_frame;
  /// A derived keyframe (format 2.0 draft): the encoder index of its base and its KDRV payload
  /// (its base field holds derived_from until the writer renumbers it; kfrm and skin_payload
  /// are then empty); format::kNone for a coded keyframe.
  std::uint32_t derived_from = format::kNone;
  std::vector<std::uint8_t> kdrv;
  bool is_derived() const { return derived_from != format::kNone; }
  /// The bytes the keyframe adds to the file: KFRM + SKIN, or KDRV.
  std::size_t stored_bytes() const { return kfrm.size() + skin_payload.size() + kdrv.size(); }
};

/// The most central frame of each class: among up to 24 evenly spaced members, the one with
/// the smallest sum of dissimilarities to the others (ties: the earliest).
std::vector<FrameIndex> central_frames(const Dictionary& dict,
                                       const std::vector<const ReebGraph*>& graphs);

/// A keyframe encoded but for its textures, whose ordinals depend on the order keyframes
/// join the file: prepare_keyframe may run for several frames at once, finish_keyframe then
/// runs in keyframe order.
struct PreparedKeyframe {
  EncodedKeyframe keyframe;  ///< all but kfrm
  KeyframeChunk chunk;       ///< texture ordinals not yet set; its Draco views point into:
  std::vector<std::vector<std::uint8_t>> draco_streams;  ///< (moving keeps their buffers)
  std::string mesh_path;
  /// Per submesh of `chunk`: the texture image to embed (resolved path), or empty.
  std::vector<std::string> texture_paths;
  std::vector<std::string> material_names;  ///< per submesh, for error messages
};

/// Binds a keyframe whose rest and weld are set to the Reeb nodes of `graph` (its source frame
/// `mesh`'s): its skin binding and SKIN payload, rest normals, bone adjacency, bone samples and
/// vertex sample. Errors: build_skin_binding's ("skin binding: ...").
Status bind_keyframe(EncodedKeyframe& kf, const Mesh& mesh, const ReebGraph& graph);

/// Encodes frame `mesh` (read from `mesh_path`, with aMRG `graph`) as a keyframe, except its
/// textures. Thread-safe (touches nothing shared).
Result<PreparedKeyframe> prepare_keyframe(const Mesh& mesh, const std::string& mesh_path,
                                          const ReebGraph& graph, const EncoderOptions& options);

/// Adds the prepared keyframe's textures to `textures` and completes its KFRM payload.
/// Errors: the texture read errors, naming the mesh and material.
Result<EncodedKeyframe> finish_keyframe(PreparedKeyframe prepared, TextureTable& textures);

/// prepare_keyframe then finish_keyframe.
/// The simplification bound of a keyframe, metres (EncoderOptions::keyframe_error_mm, or the
/// automatic bound of its quality).
double keyframe_simplify_error(const EncoderOptions& o);

Result<EncodedKeyframe> encode_keyframe(const Mesh& mesh, const std::string& mesh_path,
                                        const ReebGraph& graph, const EncoderOptions& options,
                                        TextureTable& textures);

}  // namespace t3dv::encoder_detail
