#pragma once
// Writes what a powder run reports: energy.csv (the ledger), walls.csv (force and displacement of each wall),
// trajectories.csv (traced particles) and particles_NNNNN.vtu snapshots collected in particles.pvd.
#include <memory>
#include <string>
#include <vector>

#include "dem/energy_ledger.hpp"
#include "dem/particles.hpp"
#include "io/csv.hpp"
#include "io/progress.hpp"
#include "io/vtu.hpp"
#include "scenario/observer.hpp"

namespace pdamp::io {

class DemOutput : public scenario::DemObserver {
 public:
  /// On several ranks (`n_ranks` > 1) every rank has one: each writes its piece of every snapshot,
  /// particles_NNNNN_rR.vtu, and rank 0 the series, the particles_NNNNN.pvtu of the pieces and particles.pvd.
  DemOutput(const std::string& directory, std::vector<std::uint64_t> traced_ids, ProgressLine* progress,
            int rank = 0, int n_ranks = 1);
  void on_series(const scenario::PowderView& system) override;
  void on_snapshot(const scenario::PowderView& system, int index) override;
  void on_progress(const scenario::Progress& progress) override;
  void save_output(ArchiveWriter& a) const override;
  void resume_output(ArchiveReader& a) override;

 private:
  std::string directory_;
  int rank_ = 0, n_ranks_ = 1;
  std::vector<std::uint64_t> traced_ids_;
  std::vector<std::uint32_t>
      traced_index_;  ///< where each traced particle was last seen (the engine reorders)
  ProgressLine* progress_;
  std::unique_ptr<CsvWriter> energy_, walls_, trajectories_;
  PvdCollection pvd_;
};

/// Names of the ledger's columns in energy.csv, after t.
const std::vector<std::string>& energy_columns();
std::vector<double> energy_row(double t, const dem::EnergyLedger& ledger);

/// Writes one snapshot of the particles: radius, velocity, angular velocity, contact count, id.
void write_particle_vtu(const std::string& path, const scenario::PowderView& powder);
/// The same with contact counts given (e.g. including the structure's faces).
void write_particle_vtu(const std::string& path, const dem::ParticleStore& particles,
                        const std::vector<int>& contact_counts);
/// The particles as STEM.vtu on one rank; on several, this rank's piece STEM_rR.vtu and on rank 0 STEM.pvtu,
/// the collection of the pieces. Returns the name (without folder) of STEM.vtu or STEM.pvtu (empty on ranks
/// other than 0).
std::string write_particle_pieces(const std::string& stem, int rank, int n_ranks,
                                  const dem::ParticleStore& particles,
                                  const std::vector<int>& contact_counts);
/// Snapshot `index` of the particles in `directory`: particles_NNNNN.vtu on one rank; on several, this rank's
/// piece particles_NNNNN_rR.vtu and on rank 0 particles_NNNNN.pvtu, the collection of the pieces. Returns the
/// file name a .pvd lists (empty on ranks other than 0).
std::string write_particle_snapshot(const std::string& directory, int index, int rank, int n_ranks,
                                    const dem::ParticleStore& particles,
                                    const std::vector<int>& contact_counts);

}  // namespace pdamp::io
