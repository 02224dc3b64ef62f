// Internal helpers shared by the dictionary sources.
#pragma once

#include <cmath>
#include <string>

#include "t3dv/index.h"
#include "t3dv/status.h"

namespace t3dv::detail {

/// The oracle contract: a finite dissimilarity in [0, 1].
inline bool valid_dissimilarity(double d) {
  return std::isfinite(d) && d >= 0.0 && d <= 1.0;
}

inline Status bad_dissimilarity(double d, FrameIndex a, FrameIndex b) {
  return invalid_argument("shape oracle returned " + std::to_string(d) + " for frames " +
                          std::to_string(a.value()) + " and " + std::to_string(b.value()) +
                          " (a dissimilarity must be a finite number in [0, 1])");
}

inline bool valid_tau(double tau) {
  return std::isfinite(tau) && tau > 0.0 && tau <= 1.0;
}

inline Status bad_tau(double tau) {
  return invalid_argument("tau " + std::to_string(tau) + " is outside (0, 1]");
}

}  // namespace t3dv::detail
