// Loading a MODEL (tools/model.h): the one place where the CLI turns a .t3da into a learned
// dictionary or reads the stored one of a .t3dv.
#include "model.h"

#include <cstring>
#include <nlohmann/json.hpp>

#include "t3dv/internal/reeb_descriptor.h"
#include "t3dv/io.h"
#include "t3dv/stored_dictionary.h"

namespace t3dv::cli {

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

Result<std::vector<std::string>> read_labels(const std::string& path, std::optional<double>* fps) {
  T3DV_ASSIGN_OR_RETURN(std::vector<std::uint8_t> bytes, read_file_bytes(path, 1ull << 30));
  nlohmann::json j = nlohmann::json::parse(bytes.begin(), bytes.end(), nullptr, false);
  if (j.is_discarded() || !j.is_object()) return parse_error(path + ": not a JSON object");
  if (j.contains("fps") && j["fps"].is_number() && fps && !fps->has_value())
    *fps = j["fps"].get<double>();
  if (!j.contains("frames") || !j["frames"].is_array())
    return parse_error(path + ": no \"frames\" array");
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < j["frames"].size(); ++i) {
    const auto& f = j["frames"][i];
    if (!f.is_object() || !f.contains("label") || !f["label"].is_string())
      return parse_error(path + ": frames[" + std::to_string(i) + "] has no string \"label\"");
    labels.push_back(f["label"].get<std::string>());
  }
  return labels;
}

namespace {

Status annotate(Model& m, const ModelOptions& o, std::optional<double>* fps) {
  if (o.labels.empty()) return {};
  T3DV_ASSIGN_OR_RETURN(std::vector<std::string> labels, read_labels(o.labels, fps));
  return annotate_classes(m.dict, labels).with_context(o.labels);
}

Result<Model> load_stored(const std::string& path, const ModelOptions& o) {
  Model m;
  m.path = path;
  m.stored = true;
  T3DV_ASSIGN_OR_RETURN(ContainerReader file, ContainerReader::open(path));
  if (file.find_chunk(format::kChunkDictionary) == format::kNone) {
    return not_found(path + " has no dictionary (dict) chunk");
  }
  auto parsed = read_stored_dictionary(file);
  if (!parsed.ok()) return parsed.status().with_context(path);
  m.dict = std::move(parsed->dict);
  for (std::uint32_t c = 0; c < m.dict.class_count(); ++c) {
    auto g = parse_reeb_descriptor(m.dict.classes[c].leader_descriptor);
    if (!g.ok()) {
      return g.status().with_context(path + ": class " + std::to_string(c));
    }
    if (c > 0 && g->levels != m.leader_graphs[0].levels) {
      return corrupt(path + ": class " + std::to_string(c) + ": leader descriptor with " +
                     std::to_string(g->levels) + " levels, class 0's has " +
                     std::to_string(m.leader_graphs[0].levels));
    }
    m.leader_graphs.push_back(std::move(g).value());
  }
  if (!m.leader_graphs.empty()) m.levels = m.leader_graphs[0].levels;
  const std::uint32_t n = file.header().frame_count;
  m.frame_stored.resize(n);
  for (std::uint32_t t = 0; t < n; ++t) {
    const FrameEntry e = file.frame(FrameIndex(t));
    m.frame_stored[t] = file.record_slots() > format::kSlotTransforms &&
                        e.records[format::kSlotTransforms].present();
  }
  for (const DictionaryClass& cls : m.dict.classes) {
    m.class_keyframe.push_back(file.frame(cls.leader).keyframe.value());
  }
  if (o.skims) {
    if (!parsed->skims.empty()) {
      m.skims = std::move(parsed->skims);
    } else {
      auto s = read_stored_skims(file, n);
      if (s.ok()) {
        m.skims = std::move(s).value();
      } else if (s.status().code() == StatusCode::kNotFound) {
        m.skims_missing = path + " has no skim tables (skim) chunk";
      } else {
        return s.status().with_context(path);
      }
    }
  }
  std::optional<double> fps = o.fps;
  T3DV_RETURN_IF_ERROR(annotate(m, o, &fps));
  return m;
}

Result<Model> load_analysis(const std::string& path, const ModelOptions& o) {
  Model m;
  m.path = path;
  T3DV_ASSIGN_OR_RETURN(AnalysisFile file, read_analysis(path));
  m.analysis = std::move(file);
  const AnalysisFile& a = *m.analysis;
  std::optional<double> fps = o.fps;
  std::vector<std::string> labels;
  if (!o.labels.empty()) {
    T3DV_ASSIGN_OR_RETURN(labels, read_labels(o.labels, &fps));
  }
  AnalysisOracle oracle(a);
  DictionaryOptions dopt;
  dopt.clustering.tau = o.tau;
  dopt.fps = fps.value_or(a.fps > 0 ? a.fps : 25.0);
  auto d = learn_dictionary(oracle, dopt, &m.report);
  if (!d.ok()) return d.status().with_context(path);
  m.dict = std::move(d).value();
  m.sim_calls = m.report.clustering.sim_calls + m.report.reclassification.stats.sim_calls;
  m.classes_before_reclassification = m.report.classes_before_reclassification;
  if (!labels.empty()) {
    T3DV_RETURN_IF_ERROR(annotate_classes(m.dict, labels).with_context(o.labels));
  }
  m.levels = a.levels;
  for (const DictionaryClass& cls : m.dict.classes) {
    m.leader_graphs.push_back(a.frames[cls.leader.value()].graph);
    m.class_keyframe.push_back(cls.leader.value());
  }
  m.frame_stored.assign(m.dict.frame_count(), true);
  if (o.skims) {
    T3DV_ASSIGN_OR_RETURN(SkimTables tables, compute_skims(m.dict, {}, {}, &oracle));
    m.skims = std::move(tables.levels);
  }
  return m;
}

}  // namespace

Result<Model> load_model(const std::string& path, const ModelOptions& options) {
  if (ends_with(path, ".t3dv")) return load_stored(path, options);
  return load_analysis(path, options);
}

}  // namespace t3dv::cli
