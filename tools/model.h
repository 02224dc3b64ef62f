// A MODEL of `describe`, `recognize` and `find`: a topology dictionary with the aMRG of every
// class's leader, loaded from a .t3dv (the stored dictionary, leader descriptors and skim
// tables) or from a .t3da (the dictionary learned on the fly with --tau, --labels).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "t3dv/container.h"
#include "t3dv/dictionary.h"
#include "t3dv/internal/analysis_file.h"
#include "t3dv/internal/reeb_oracle.h"
#include "t3dv/internal/topology.h"
#include "t3dv/skim.h"
#include "t3dv/status.h"

namespace t3dv::cli {

/// SIM over the frames of an analysis file, with its proven lower bound (exact pruning).
class AnalysisOracle : public ReebOracle {
 public:
  explicit AnalysisOracle(const AnalysisFile& file) : ReebOracle(graphs_of(file)) {}

 private:
  static std::vector<const ReebGraph*> graphs_of(const AnalysisFile& file) {
    std::vector<const ReebGraph*> g;
    for (const FrameAnalysis& f : file.frames) g.push_back(&f.graph);
    return g;
  }
};

/// labels.json: {"fps": F, "frames": [{"label": "..."}, ...]}; returns the labels and sets *fps
/// when the file has one and *fps is empty. Errors: kNotFound, kParseError naming the file.
Result<std::vector<std::string>> read_labels(const std::string& path, std::optional<double>* fps);

struct ModelOptions {
  double tau = 0.1;           ///< .t3da only: the class threshold
  std::string labels;         ///< labels.json of the training frames (optional)
  std::optional<double> fps;  ///< --fps
  bool skims = true;          ///< compute (.t3da) or read (.t3dv) the skim levels
};

/// A loaded model.
struct Model {
  std::string path;
  bool stored = false;  ///< from a .t3dv (else learned from a .t3da)
  Dictionary dict;
  std::vector<ReebGraph> leader_graphs;  ///< per class: its leader's aMRG
  int levels = kDefaultReebLevels;       ///< R of the leader graphs
  /// Skim levels 0..3 (empty when not requested, or a .t3dv without a skim chunk).
  std::vector<SkimLevel> skims;
  std::string skims_missing;  ///< why skims is empty for a .t3dv (the error message)
  /// Per frame: whether it has its own transforms (a .t3dv's index; all true for a .t3da).
  std::vector<bool> frame_stored;
  /// Per class: the keyframe the codec deforms (a .t3dv: its leader frame's keyframe; a
  /// .t3da: the leader frame stands in).
  std::vector<std::uint32_t> class_keyframe;
  // .t3da only:
  std::optional<AnalysisFile> analysis;
  LearningReport report;
  std::uint64_t sim_calls = 0;  ///< SIM calls of learning (0 for a .t3dv)
  std::uint32_t classes_before_reclassification = 0;
};

/// Loads MODEL: a path ending in .t3dv is opened with ContainerReader and its dict (and, with
/// options.skims, skim) chunks read; any other path is read as a .t3da. With options.labels the
/// classes are (re-)annotated from that labels file (its frame count must match the model's).
/// Errors: kNotFound ("IN.t3dv has no dictionary (dict) chunk"), the reader's and parsers'
/// errors prefixed with the path, kInvalidArgument (labels of another frame count).
Result<Model> load_model(const std::string& path, const ModelOptions& options);

/// True for paths ending in `suffix`.
bool ends_with(const std::string& s, const char* suffix);

}  // namespace t3dv::cli
