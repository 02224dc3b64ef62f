// The Bjøntegaard delta rate (VCEG-M33, as MPEG reports codec comparisons): the average rate
// difference of a test curve against a reference curve at equal quality, from cubic fits of
// log10(rate) as a function of PSNR, integrated over the PSNR range both curves cover.
#pragma once

#include <string>
#include <vector>

namespace t3dv::bench {

/// One rate–distortion point: rate (any unit, > 0, the same for both curves) and PSNR in dB.
struct RdPoint {
  double rate = 0;
  double psnr_db = 0;
};

/// Least-squares polynomial of degree `degree` through (x, y), coefficients c[0] + c[1] x + ...
/// Precondition: x.size() == y.size() > degree.
std::vector<double> polyfit(const std::vector<double>& x, const std::vector<double>& y, int degree);

/// BD-rate of `test` against `reference` in percent (−50 = half the rate at equal PSNR).
/// Each curve is fitted with degree min(3, points − 1); points with a non-finite PSNR or a
/// non-positive rate are ignored. NaN when either curve has fewer than 2 usable points or the
/// PSNR ranges do not overlap.
double bd_rate_percent(const std::vector<RdPoint>& reference, const std::vector<RdPoint>& test);

/// Checks bd_rate_percent on synthetic curves whose answer is known (half rate → −50 %,
/// double rate → +100 %, a PSNR shift of a log-linear curve, disjoint ranges → NaN).
/// Returns an empty string when all pass, else a description of the first failure.
std::string bd_rate_self_check();

}  // namespace t3dv::bench
