// The sections of the `t3dv report` page, each built from data the command gathered: the class
// timeline, the Markov graph (Graphviz), the skim levels (from the dictionary); the chunk sizes,
// the per-frame bytes and PSNR plots, the heat map and the thumbnails (from the file and the
// optional reference capture).
#pragma once

#include <string>
#include <vector>

#include "heatmap.h"
#include "html.h"
#include "psnr.h"
#include "t3dv/container.h"
#include "t3dv/dictionary.h"
#include "t3dv/skim.h"
#include "thumbnails.h"

namespace t3dv::report {

/// A band of class runs (colour per class id) and a band of action labels (each class's stored
/// label), with a legend of the largest classes and every label. One <svg>.
Section timeline_section(const Dictionary& dict);

/// The Markov graph laid out by `dot`: node size and label from the class's frame count, label
/// and stay probability; edge width from the transition count (self transitions shown as the
/// stay probability). One <svg>. Errors: those of render_dot_svg.
Result<Section> markov_section(const Dictionary& dict);

/// The skim levels: a table (stored frames, kept frames, ratio) and one band per level showing
/// the kept timeline. One <svg> when `levels` is non-empty; else a note with `missing`.
Section skim_section(const std::vector<SkimLevel>& levels, std::uint32_t frame_count, double fps,
                     const std::string& missing);

/// Bytes by chunk type (count, payload, with headers and padding, share): a table and one <svg>.
Section chunks_section(const ContainerReader& file);

/// Per-frame record bytes from the index (one <svg>), and with `psnr` non-empty the sampled
/// PSNR plot before it (one more <svg>); `sampled_note` explains the sampling.
Section per_frame_section(const ContainerReader& file, const std::vector<FramePsnr>& psnr,
                          const std::string& reference, const std::string& sampled_note);

/// The heat map as an embedded PNG (one <img>), with `what` describing the items.
/// Errors: PNG encoding.
Result<Section> heat_map_section(const HeatMap& map, const std::string& what, double tau);

/// The thumbnails, one <img> each, with `keyframe_count` the file's total.
Section thumbnails_section(const std::vector<Thumbnail>& thumbs, std::uint32_t keyframe_count);

}  // namespace t3dv::report
