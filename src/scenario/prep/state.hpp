#pragma once
// Where the settle protocol is, beyond its engines' states (docs/prepare.md): what a checkpoint holds of the
// phase loops' variables, and where a resumed preparation re-enters them.
#include <cstdint>

#include "scenario/prep_powder.hpp"

namespace pdamp::scenario::prep {

/// What the progress line expects of a packing's closing and rest: their length [s] (the mean measured on the
/// packings before, or guessed), and the particle-steps of everything after this packing.
struct RestPlan {
  double rest_time = 0.0;
  double work_after = 0.0;
};

struct ProtocolState {
  enum Stage : std::int32_t { kRain = 1, kSettle = 2, kCompress = 3 };
  std::int32_t stage = kRain;
  std::uint64_t rain_next = 0;  ///< the rain's next particle
  std::uint64_t k = 0;          ///< the targets whose packings are made
  double last_row_phi = -1.0;   ///< Phi of the compression record's last bed row
  /// The engine of the packing being made (a branch of the bed), or null; its phase and plan.
  PrepPowder* branch = nullptr;
  std::int32_t branch_resting = 0;  ///< 0 while the closing plate moves, 1 at rest
  double branch_t0 = 0.0;           ///< the closing's start [s]
  double branch_t1 = 0.0;           ///< the rest's start [s]
  RestPlan plan;
};

}  // namespace pdamp::scenario::prep
