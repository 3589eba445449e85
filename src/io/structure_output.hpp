#pragma once
// Writes what a structure run reports: monitor.csv (t,ux,uy,uz of the monitor node, every step), energy.csv
// (kinetic, strain, external work, and their difference: the numerical dissipation), and mesh_NNNNN.vtu
// snapshots with the displacement and velocity fields, collected in mesh.pvd.
#include <memory>
#include <string>

#include "fem/runner.hpp"
#include "io/csv.hpp"
#include "io/progress.hpp"
#include "io/vtu.hpp"

namespace pdamp::io {

class StructureOutput {
 public:
  /// `resume`: the files exist (a run going on from a checkpoint); resume_output reopens them.
  StructureOutput(const std::string& directory, std::int32_t monitor_node, std::int64_t snapshot_every,
                  std::int64_t n_steps, ProgressLine* progress, bool resume = false);
  void operator()(const fem::StepView& view);
  void save_output(ArchiveWriter& a) const;
  void resume_output(ArchiveReader& a);
  /// A resumed run: the steps done before, for the progress line's rate.
  void set_steps_before(std::int64_t steps);

 private:
  std::string directory_;
  std::int32_t monitor_;
  std::int64_t snapshot_every_, n_steps_;
  ProgressLine* progress_;
  std::unique_ptr<CsvWriter> monitor_csv_, energy_csv_;
  PvdCollection pvd_;
  int snapshot_ = 0;
  double start_seconds_ = 0.0;
  std::int64_t steps_before_ = 0;  ///< a resumed run's steps before this process
};

/// One mesh snapshot: hexahedra with point fields displacement and velocity.
void write_mesh_vtu(const std::string& path, const fem::Mesh& mesh, const std::vector<double>& displacement,
                    const std::vector<double>& velocity);

}  // namespace pdamp::io
