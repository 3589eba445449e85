#include "dem/plane_wall.hpp"

#include <algorithm>

namespace pdamp::dem {

Vec3 WallMotion::displacement(double t) const {
  switch (kind) {
    case Kind::fixed:
      return Vec3{};
    case Kind::velocity:
      return t * velocity;
    case Kind::displacement_table: {
      if (times.empty()) return Vec3{};
      if (t <= times.front()) return displacements.front();
      if (t >= times.back()) return displacements.back();
      const auto upper = std::upper_bound(times.begin(), times.end(), t);
      const std::size_t k = static_cast<std::size_t>(upper - times.begin());
      const double s = (t - times[k - 1]) / (times[k] - times[k - 1]);
      return (1.0 - s) * displacements[k - 1] + s * displacements[k];
    }
  }
  return Vec3{};
}

}  // namespace pdamp::dem
