#pragma once
// The deposited bed of a preparation saved to a file and read back (docs/prepare.md, "The bed cache"): a
// study whose variants differ only after the deposition (the powder's stiffness under a fixed deposition
// stiffness) deposits the bed once. The file holds the particles in the engine's order with every array as
// stored, and the contact state keyed by ids (dem::ContactState), in the machine's binary layout: a cache,
// not an exchange format. It is found by the key of the deposition's inputs (deposition_key), whose text the
// file also holds, so that a stale or colliding file is never read as the bed asked for.
#include <string>

#include "dem/dem_system.hpp"
#include "dem/particles.hpp"
#include "scenario/packing_preparation.hpp"

namespace pdamp::scenario {

/// Every input that decides the deposited bed, as text (17 significant digits): the powder's sizes and seed,
/// the bed's volume, the cavity, the deposition's law, dt, skin, gravity and rest criteria, the rain. Not the
/// code: after a change of the engine, clear the cache.
std::string deposition_key(const PackingParams& p);

/// bed_<16 hex digits of the key's FNV-1a hash>.bin
std::string bed_file_name(const std::string& key);

/// Writes the bed under a temporary name and renames it into place, so that a reader never sees half a file.
void save_bed(const std::string& path, const std::string& key, const dem::ParticleStore& particles,
              const dem::ContactState& state);

/// Reads the bed saved under `key` into `particles` and `state`; false, touching neither, when the file does
/// not exist or holds another key. A file that holds the key but is cut short is an error.
bool load_bed(const std::string& path, const std::string& key, dem::ParticleStore& particles,
              dem::ContactState& state);

}  // namespace pdamp::scenario
