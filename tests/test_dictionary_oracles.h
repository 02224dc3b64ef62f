// Synthetic shape oracles for the dictionary tests and benchmark: a "pose" vector per frame,
// following a motion script of held poses, moves between poses and repeated cycles.
//
// dissimilarity = min(1, sum_i w_i |x_i(a) - x_i(b)|^1.5) — not a metric (the power breaks the
// triangle inequality), like SIM; lower_bound = the same sum over the first `lb_dims`
// coordinates only, a partial sum of non-negative terms and therefore <= dissimilarity (the
// analogue of a coarse-level-only SIM).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "t3dv/dictionary.h"

namespace t3dv::testing {

struct ScriptedSequence {
  std::vector<std::vector<double>> poses;  // per frame
  std::vector<std::string> labels;         // per frame: the script's action name
};

/// A motion script: `pose_count` key poses; the sequence alternates holds (10–60 frames, small
/// jitter), moves (8–30 frames) to another pose, and with some probability repeats the last
/// few-pose cycle (revisits). Deterministic for a seed.
/// The key poses depend on `pose_seed` only, the script (order, timing, noise) on `seed`, so
/// two seeds with one pose_seed are two performances of the same poses.
inline ScriptedSequence scripted_sequence(std::uint32_t frames, std::uint32_t seed,
                                          std::uint32_t pose_count = 12, std::uint32_t dims = 8,
                                          double jitter = 0.004, std::uint32_t pose_seed = 1) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<double>> key(pose_count, std::vector<double>(dims));
  {
    std::mt19937 prng(pose_seed * 7919u + 17u);
    for (auto& p : key)
      for (auto& x : p) x = u(prng);
  }
  std::mt19937 rng(seed);
  ScriptedSequence s;
  std::normal_distribution<double> noise(0.0, jitter);
  std::uint32_t cur = 0;
  std::vector<std::uint32_t> history{0};
  auto emit = [&](const std::vector<double>& p, const std::string& label) {
    if (s.poses.size() >= frames) return;
    std::vector<double> q = p;
    for (auto& x : q) x += noise(rng);
    s.poses.push_back(std::move(q));
    s.labels.push_back(label);
  };
  auto hold = [&](std::uint32_t pose) {
    const std::uint32_t n = 10 + rng() % 51;
    for (std::uint32_t i = 0; i < n; ++i) emit(key[pose], "pose" + std::to_string(pose));
  };
  auto move = [&](std::uint32_t from, std::uint32_t to) {
    const std::uint32_t n = 8 + rng() % 23;
    for (std::uint32_t i = 1; i < n; ++i) {
      std::vector<double> p(dims);
      const double a = double(i) / n;
      for (std::uint32_t d = 0; d < dims; ++d) p[d] = (1 - a) * key[from][d] + a * key[to][d];
      emit(p, "move" + std::to_string(from) + "-" + std::to_string(to));
    }
  };
  hold(cur);
  while (s.poses.size() < frames) {
    if (history.size() >= 3 && u(rng) < 0.4) {
      // Repeat the last cycle of 2–3 poses (a revisited action).
      const std::uint32_t len = 2 + rng() % 2;
      const std::size_t start = history.size() - std::min<std::size_t>(len, history.size());
      std::vector<std::uint32_t> seq(history.begin() + start, history.end());
      for (std::uint32_t p : seq) {
        move(cur, p);
        cur = p;
        hold(cur);
      }
      continue;
    }
    std::uint32_t next = rng() % pose_count;
    if (next == cur) next = (next + 1) % pose_count;
    move(cur, next);
    cur = next;
    history.push_back(cur);
    hold(cur);
  }
  return s;
}

class PoseOracle : public ShapeOracle {
 public:
  PoseOracle(std::vector<std::vector<double>> poses, double scale = 2.0, std::uint32_t lb_dims = 3,
             double cost_us = 0.0)
      : poses_(std::move(poses)), scale_(scale), lb_dims_(lb_dims), cost_us_(cost_us) {}
  std::uint32_t frame_count() const override { return static_cast<std::uint32_t>(poses_.size()); }
  double dissimilarity(FrameIndex a, FrameIndex b) const override {
    ++calls_;
    if (cost_us_ > 0) burn();
    return partial(a, b, static_cast<std::uint32_t>(poses_[a.value()].size()));
  }
  double lower_bound(FrameIndex a, FrameIndex b) const override {
    return lb_dims_ == 0 ? 0.0 : partial(a, b, lb_dims_);
  }
  std::uint64_t calls() const { return calls_; }
  /// Dissimilarity of an outside pose to frame b (for recognition / queries).
  double against(const std::vector<double>& p, FrameIndex b) const {
    double s = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      s += std::pow(std::abs(p[i] - poses_[b.value()][i]), 1.5);
    return std::min(1.0, scale_ * s);
  }

 private:
  double partial(FrameIndex a, FrameIndex b, std::uint32_t dims) const {
    const auto& x = poses_[a.value()];
    const auto& y = poses_[b.value()];
    double s = 0;
    for (std::uint32_t i = 0; i < dims; ++i) s += std::pow(std::abs(x[i] - y[i]), 1.5);
    return std::min(1.0, scale_ * s);
  }
  void burn() const {  // busy-wait: the cost of a real SIM call
    const auto end =
        std::chrono::steady_clock::now() + std::chrono::nanoseconds(std::int64_t(cost_us_ * 1000));
    while (std::chrono::steady_clock::now() < end) {
    }
  }
  std::vector<std::vector<double>> poses_;
  double scale_;
  std::uint32_t lb_dims_;
  double cost_us_;
  mutable std::uint64_t calls_ = 0;
};

/// An oracle given by a class label per frame: 0 within a label, 1 across (for hand-written
/// timelines: frame t's shape is its letter).
class LabelOracle : public ShapeOracle {
 public:
  explicit LabelOracle(std::vector<int> shape, std::vector<std::vector<double>> table = {})
      : shape_(std::move(shape)), table_(std::move(table)) {}
  std::uint32_t frame_count() const override { return static_cast<std::uint32_t>(shape_.size()); }
  double dissimilarity(FrameIndex a, FrameIndex b) const override {
    const int x = shape_[a.value()], y = shape_[b.value()];
    if (x == y) return 0.0;
    if (!table_.empty()) return table_[x][y];
    return 1.0;
  }

 private:
  std::vector<int> shape_;
  std::vector<std::vector<double>> table_;
};

}  // namespace t3dv::testing
