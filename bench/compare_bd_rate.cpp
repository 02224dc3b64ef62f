#include "compare_bd_rate.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

namespace t3dv::bench {

std::vector<double> polyfit(const std::vector<double>& x, const std::vector<double>& y,
                            int degree) {
  const Eigen::Index n = Eigen::Index(x.size());
  Eigen::MatrixXd a(n, degree + 1);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    double p = 1;
    for (int d = 0; d <= degree; ++d, p *= x[std::size_t(i)]) a(i, d) = p;
    b(i) = y[std::size_t(i)];
  }
  const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
  return std::vector<double>(c.data(), c.data() + c.size());
}

namespace {

// ∫_lo^hi of the polynomial c.
double integrate(const std::vector<double>& c, double lo, double hi) {
  double s = 0;
  for (std::size_t d = 0; d < c.size(); ++d) {
    s += c[d] * (std::pow(hi, double(d + 1)) - std::pow(lo, double(d + 1))) / double(d + 1);
  }
  return s;
}

struct Fit {
  std::vector<double> coeffs;
  double lo = 0, hi = 0;
  bool ok = false;
};

// log10(rate) as a polynomial of PSNR. PSNR is centred for conditioning (a shift of the
// variable changes nothing in the integral once lo/hi are shifted the same way).
Fit fit_curve(const std::vector<RdPoint>& curve, double centre) {
  std::vector<double> x, y;
  for (const RdPoint& p : curve) {
    if (std::isfinite(p.psnr_db) && p.rate > 0) {
      x.push_back(p.psnr_db - centre);
      y.push_back(std::log10(p.rate));
    }
  }
  Fit f;
  if (x.size() < 2) return f;
  f.coeffs = polyfit(x, y, std::min<int>(3, int(x.size()) - 1));
  f.lo = *std::min_element(x.begin(), x.end());
  f.hi = *std::max_element(x.begin(), x.end());
  f.ok = true;
  return f;
}

}  // namespace

double bd_rate_percent(const std::vector<RdPoint>& reference, const std::vector<RdPoint>& test) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  double sum = 0;
  int n = 0;
  for (const auto* c : {&reference, &test}) {
    for (const RdPoint& p : *c) {
      if (std::isfinite(p.psnr_db)) sum += p.psnr_db, ++n;
    }
  }
  if (n == 0) return nan;
  const double centre = sum / n;
  const Fit r = fit_curve(reference, centre), t = fit_curve(test, centre);
  if (!r.ok || !t.ok) return nan;
  const double lo = std::max(r.lo, t.lo), hi = std::min(r.hi, t.hi);
  if (!(hi > lo)) return nan;
  const double diff = (integrate(t.coeffs, lo, hi) - integrate(r.coeffs, lo, hi)) / (hi - lo);
  return (std::pow(10.0, diff) - 1.0) * 100.0;
}

std::string bd_rate_self_check() {
  // A convex, non-log-linear reference curve.
  std::vector<RdPoint> ref;
  for (int i = 0; i < 6; ++i) {
    ref.push_back({1000.0 * std::pow(2.0, i) * (1.0 + 0.1 * i * i), 50.0 + 3.0 * i - 0.2 * i * i});
  }
  auto scaled = [&](double k) {
    std::vector<RdPoint> c = ref;
    for (RdPoint& p : c) p.rate *= k;
    return c;
  };
  auto near = [](double a, double b) { return std::abs(a - b) < 1e-6; };
  if (double v = bd_rate_percent(ref, scaled(0.5)); !near(v, -50.0)) {
    return "half rate gave " + std::to_string(v) + " %, expected -50 %";
  }
  if (double v = bd_rate_percent(ref, scaled(2.0)); !near(v, 100.0)) {
    return "double rate gave " + std::to_string(v) + " %, expected +100 %";
  }
  if (double v = bd_rate_percent(ref, ref); !near(v, 0.0)) {
    return "identical curves gave " + std::to_string(v) + " %, expected 0 %";
  }
  // log10 R = 1 + 0.1 PSNR; the test reaches each rate with 3 dB more, so at equal PSNR it
  // needs 10^(−0.3) of the rate: −49.88 %. Different sample points on each curve.
  std::vector<RdPoint> a, b;
  for (int i = 0; i < 5; ++i) {
    const double pa = 40.0 + 4.0 * i, pb = 41.0 + 3.5 * i;
    a.push_back({std::pow(10.0, 1 + 0.1 * pa), pa});
    b.push_back({std::pow(10.0, 1 + 0.1 * (pb - 3.0)), pb});
  }
  const double expect = (std::pow(10.0, -0.3) - 1.0) * 100.0;
  if (double v = bd_rate_percent(a, b); !near(v, expect)) {
    return "3 dB shift gave " + std::to_string(v) + " %, expected " + std::to_string(expect);
  }
  std::vector<RdPoint> far = ref;
  for (RdPoint& p : far) p.psnr_db += 100.0;
  if (!std::isnan(bd_rate_percent(ref, far))) return "disjoint PSNR ranges did not give NaN";
  return "";
}

}  // namespace t3dv::bench
