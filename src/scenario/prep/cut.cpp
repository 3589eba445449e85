#include "scenario/prep/cut.hpp"

#include <algorithm>

namespace pdamp::scenario::prep {

std::size_t cut_to_target(PrepPowder& system, const PackingParams& p, double target) {
  const Vec3 size = p.cavity_size;
  std::vector<ParticleHeight> order = system.heights();
  std::sort(order.begin(), order.end(), [](const ParticleHeight& a, const ParticleHeight& b) {
    return a.z != b.z ? a.z < b.z : a.id < b.id;
  });
  // The count whose volume is nearest to the target's.
  const double area = size.x * size.y;
  const double wanted = target * area * size.z;
  double volume = 0.0;
  std::size_t keep = 0;
  while (keep < order.size()) {
    const double v = sphere_volume(order[keep].radius);
    if (volume + v > wanted && volume + v - wanted > wanted - volume) break;
    volume += v;
    ++keep;
  }
  std::vector<std::uint64_t> removed;
  for (std::size_t k = keep; k < order.size(); ++k) removed.push_back(order[k].id);
  system.remove_particles(removed);
  return keep;
}

}  // namespace pdamp::scenario::prep
