#include "fem/loads.hpp"

#include <algorithm>
#include <cmath>

namespace pdamp::fem {

double TimeCurve::operator()(double t) const {
  if (points.empty()) return 0.0;
  // First point strictly later than t: at a jump, t_k == t selects the later of the two points.
  const auto next = std::upper_bound(points.begin(), points.end(), t,
                                     [](double value, const auto& p) { return value < p.first; });
  if (next == points.begin()) return points.front().second;
  if (next == points.end()) return points.back().second;
  const auto& [t0, f0] = *(next - 1);
  const auto& [t1, f1] = *next;
  return f0 + (f1 - f0) * (t - t0) / (t1 - t0);
}

void TimeCurve::validate(const char* where) const {
  PDAMP_REQUIRE(!points.empty(), "{}: needs at least one (t, factor) point", where);
  for (std::size_t k = 0; k < points.size(); ++k) {
    PDAMP_REQUIRE(std::isfinite(points[k].first) && std::isfinite(points[k].second),
                  "{}[{}]: ({}, {}) is not finite", where, k, points[k].first, points[k].second);
    if (k > 0)
      PDAMP_REQUIRE(points[k].first >= points[k - 1].first,
                    "{}[{}]: t = {} is before t = {} of the point before", where, k, points[k].first,
                    points[k - 1].first);
    if (k > 1)
      PDAMP_REQUIRE(points[k].first > points[k - 2].first, "{}[{}]: three points at t = {}", where, k,
                    points[k].first);
  }
}

}  // namespace pdamp::fem
