#pragma once
// Plane walls of the powder model: fixed, or moved by a prescribed velocity or displacement history (e.g. the
// compression plate of packing preparation). A wall acts on the side its normal points to.
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace pdamp::dem {

/// Prescribed rigid translation of a wall: d(t) = velocity * t, or a piecewise-linear table of displacements
/// (held constant outside the table).
struct WallMotion {
  enum class Kind { fixed, velocity, displacement_table };
  Kind kind = Kind::fixed;
  Vec3 velocity;
  std::vector<double> times;
  std::vector<Vec3> displacements;

  Vec3 displacement(double t) const;
};

struct PlaneWall {
  std::string name;
  Vec3 point;   ///< a point of the plane at t = 0
  Vec3 normal;  ///< unit normal, towards the particles
  WallMotion motion;
  double friction = -1.0;  ///< coefficient of friction with particles; < 0 means the powder's value

  Vec3 point_at(double t) const { return point + motion.displacement(t); }
};

}  // namespace pdamp::dem
