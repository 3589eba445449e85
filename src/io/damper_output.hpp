#pragma once
// Writes what a damper run reports:
//  - monitor.csv: t,ux,uy,uz of the monitor node, every step;
//  - coupling.csv: t, coupling iterations, the criterion's last value, Newton iterations, every step;
//  - energy.csv: the powder's ledger (face contacts included), the structure's kinetic and strain energy and
//    external work, the interface work on each side, and the structure's numerical dissipation;
//  - particles_NNNNN.vtu and mesh_NNNNN.vtu snapshots in one ParaView collection, damper.pvd (parts 0 and 1);
//    on several ranks each rank's particles_NNNNN_rR.vtu, and particles_NNNNN.pvtu of the pieces.
#include <memory>
#include <string>

#include "io/csv.hpp"
#include "io/progress.hpp"
#include "io/vtu.hpp"
#include "scenario/damper_case.hpp"

namespace pdamp::io {

class DamperOutput : public scenario::DamperObserver {
 public:
  /// `resume`: the files exist (a run going on from a checkpoint); resume_output reopens them. On several
  /// ranks (`n_ranks` > 1) every rank has one: each writes its piece of every snapshot,
  /// particles_NNNNN_rR.vtu; rank 0 writes the rest, with particles_NNNNN.pvtu for the pieces.
  DamperOutput(const std::string& directory, ProgressLine* progress, bool resume = false, int rank = 0,
               int n_ranks = 1);
  void on_step(const scenario::DamperView& view) override;
  void on_series(const scenario::DamperView& view) override;
  void on_snapshot(const scenario::DamperView& view, int index) override;
  void on_progress(const scenario::Progress& progress) override;
  void save_output(ArchiveWriter& a) const override;
  void resume_output(ArchiveReader& a) override;

 private:
  std::string directory_;
  ProgressLine* progress_;
  int rank_ = 0, n_ranks_ = 1;
  std::unique_ptr<CsvWriter> monitor_, coupling_, energy_;
  PvdCollection pvd_;
};

/// Columns of a damper's energy.csv after t.
const std::vector<std::string>& damper_energy_columns();

}  // namespace pdamp::io
