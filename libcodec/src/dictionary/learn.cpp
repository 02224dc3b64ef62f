// learn_dictionary: the stages of §4 in order, and the derived tables.
#include "oracle_check.h"
#include "t3dv/dictionary.h"

namespace t3dv {

Status rebuild_derived(Dictionary& dict, const CycleOptions& options) {
  const std::uint32_t k = dict.class_count();
  std::vector<std::uint32_t> sizes(k, 0);
  std::vector<FrameIndex> first(k, FrameIndex::invalid());
  for (std::uint32_t t = 0; t < dict.frame_class.size(); ++t) {
    const std::uint32_t c = dict.frame_class[t].value();
    if (c >= k)
      return invalid_argument("frame " + std::to_string(t) + " names class " + std::to_string(c) +
                              " of " + std::to_string(k));
    if (sizes[c]++ == 0) first[c] = FrameIndex(t);
  }
  for (std::uint32_t c = 0; c < k; ++c) {
    if (sizes[c] == 0) return invalid_argument("class " + std::to_string(c) + " has no frame");
    if (dict.classes[c].leader != first[c])
      return invalid_argument("the leader of class " + std::to_string(c) +
                              " is not its first frame");
    dict.classes[c].size = sizes[c];
  }
  dict.graph = MarkovGraph(std::move(sizes), count_transitions(dict.frame_class));
  dict.cycles = find_cycles(dict.frame_class, dict.graph, options);
  return {};
}

Result<Dictionary> learn_dictionary(const ShapeOracle& oracle, const DictionaryOptions& options,
                                    LearningReport* report) {
  if (!(options.fps > 0.0) || !std::isfinite(options.fps))
    return invalid_argument("fps must be a finite number > 0");
  T3DV_ASSIGN_OR_RETURN(Clustering clustering, cluster_leader_rule(oracle, options.clustering));
  LearningReport rep;
  rep.clustering = clustering.stats;
  rep.classes_before_reclassification = clustering.class_count();
  T3DV_ASSIGN_OR_RETURN(rep.reclassification, reclassify_isolated(oracle, options.clustering.tau,
                                                                  options.isolated, clustering));
  Dictionary dict;
  dict.tau = options.clustering.tau;
  dict.fps = options.fps;
  dict.frame_class = std::move(clustering.frame_class);
  dict.classes.resize(clustering.class_count());
  for (std::uint32_t c = 0; c < clustering.class_count(); ++c)
    dict.classes[c].leader = clustering.leaders[c];
  T3DV_RETURN_IF_ERROR(rebuild_derived(dict, options.cycles));
  if (report) *report = rep;
  return dict;
}

}  // namespace t3dv
