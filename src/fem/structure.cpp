#include "fem/structure.hpp"

#include "core/error.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

namespace pdamp::fem {

StructureParams paper_beam_params() {
  StructureParams p;
  p.material = SvkMaterial{8000.0, 175.0e9, 0.27};
  p.dirichlet = {DirichletCondition{"clamp", {true, true, true}}};
  SurfaceLoad load;
  load.face_set = "load";
  load.pressure = 1.0e5;
  load.curve = paper_excitation_curve();
  p.surface_loads = {load};
  return p;
}

StructuralModel::StructuralModel(Mesh mesh, const StructureParams& params)
    : mesh_(std::move(mesh)), params_(params) {
  params_.material.validate("structure.material");
  for (std::size_t k = 0; k < params_.surface_loads.size(); ++k) {
    const auto where = fmt::format("structure.surface_loads[{}].curve", k);
    params_.surface_loads[k].curve.validate(where.c_str());
  }
  validate_mesh(mesh_, params_.mesh_checks);
  number_dofs();
  build_element_data();
  build_pattern();
  build_mass_and_loads();
}

void StructuralModel::number_dofs() {
  std::vector<char> fixed(n_full_dofs(), 0);
  for (const DirichletCondition& bc : params_.dirichlet) {
    for (const std::int32_t node : mesh_.node_set(bc.node_set))
      for (int i = 0; i < 3; ++i)
        if (bc.fixed[i]) fixed[3 * node + i] = 1;
  }
  full_to_free_.assign(n_full_dofs(), -1);
  free_to_full_.clear();
  for (std::int32_t k = 0; k < n_full_dofs(); ++k) {
    if (fixed[k]) continue;
    full_to_free_[k] = static_cast<std::int32_t>(free_to_full_.size());
    free_to_full_.push_back(k);
  }
  PDAMP_REQUIRE(!free_to_full_.empty(), "structure: every DOF is fixed by a Dirichlet condition");
}

void StructuralModel::build_element_data() {
  const std::int32_t n_elements = mesh_.n_elements();
  // Distinct geometries: node positions relative to node 0, quantised at 1e-12 of the mesh's size, so
  // translated copies of an element (a structured mesh) share one set of Gauss-point data.
  Vec3 lo = mesh_.nodes[0], hi = mesh_.nodes[0];
  for (const Vec3& x : mesh_.nodes)
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], x[d]), hi[d] = std::max(hi[d], x[d]);
  const double quantum = 1e-12 * norm(hi - lo);
  std::map<std::array<std::int64_t, 21>, std::int32_t> geometry_of_key;
  element_geometry_.resize(n_elements);
  std::vector<std::vector<std::int32_t>> elements_of_geometry;
  for (std::int32_t e = 0; e < n_elements; ++e) {
    const Hex8Coords X = mesh_.element_coordinates(e);
    std::array<std::int64_t, 21> key;
    for (int a = 1; a < 8; ++a)
      for (int d = 0; d < 3; ++d) key[3 * (a - 1) + d] = std::llround((X[a][d] - X[0][d]) / quantum);
    const auto [it, inserted] =
        geometry_of_key.try_emplace(key, static_cast<std::int32_t>(geometries_.size()));
    if (inserted) {
      geometries_.push_back(hex8_geometry(X));
      elements_of_geometry.emplace_back();
    }
    element_geometry_[e] = it->second;
    elements_of_geometry[it->second].push_back(e);
  }

  // Batches of n_hex8_lanes elements: full batches of one geometry share its broadcast Gauss-point data;
  // the remainders are pooled into mixed batches that carry their own.
  std::vector<std::int32_t> mixed;
  for (std::size_t g = 0; g < geometries_.size(); ++g) {
    const auto& list = elements_of_geometry[g];
    const std::size_t n_full = list.size() / n_hex8_lanes;
    if (n_full > 0) {
      Hex8GeometryBatch shared{};
      for (int l = 0; l < n_hex8_lanes; ++l) set_lane(shared, l, geometries_[g]);
      geometry_batches_.push_back(shared);
    }
    for (std::size_t b = 0; b < n_full; ++b) {
      Batch batch{};
      batch.n_elements = n_hex8_lanes;
      batch.geometry_batch = static_cast<std::int32_t>(geometry_batches_.size()) - 1;
      for (int l = 0; l < n_hex8_lanes; ++l) batch.elements[l] = list[b * n_hex8_lanes + l];
      batches_.push_back(batch);
    }
    mixed.insert(mixed.end(), list.begin() + n_full * n_hex8_lanes, list.end());
  }
  std::sort(mixed.begin(), mixed.end());
  for (std::size_t start = 0; start < mixed.size(); start += n_hex8_lanes) {
    Batch batch{};
    batch.n_elements = static_cast<std::int32_t>(std::min<std::size_t>(n_hex8_lanes, mixed.size() - start));
    Hex8GeometryBatch own{};  // zero lanes contribute nothing
    for (int l = 0; l < batch.n_elements; ++l) {
      batch.elements[l] = mixed[start + l];
      set_lane(own, l, geometries_[element_geometry_[batch.elements[l]]]);
    }
    batch.geometry_batch = static_cast<std::int32_t>(geometry_batches_.size());
    geometry_batches_.push_back(own);
    batches_.push_back(batch);
  }

  // Node -> (element, local node) incidence, in element order: the fixed summation order of the
  // nodal forces.
  node_incidence_offsets_.assign(n_nodes() + 1, 0);
  for (const Hex8Nodes& hex : mesh_.hexes)
    for (const std::int32_t n : hex) ++node_incidence_offsets_[n + 1];
  std::partial_sum(node_incidence_offsets_.begin(), node_incidence_offsets_.end(),
                   node_incidence_offsets_.begin());
  node_incidence_.resize(node_incidence_offsets_.back());
  std::vector<std::int32_t> fill(node_incidence_offsets_.begin(), node_incidence_offsets_.end() - 1);
  for (std::int32_t e = 0; e < n_elements; ++e)
    for (int a = 0; a < 8; ++a) node_incidence_[fill[mesh_.hexes[e][a]]++] = 8 * e + a;

  // Greedy element colouring: no two elements of a colour share a node, so a colour's elements can add
  // into the matrix concurrently, and the colour order fixes the summation order.
  std::vector<std::uint64_t> node_colours(n_nodes(), 0);
  std::vector<int> colour(n_elements);
  int n_colours = 0;
  for (std::int32_t e = 0; e < n_elements; ++e) {
    std::uint64_t used = 0;
    for (const std::int32_t n : mesh_.hexes[e]) used |= node_colours[n];
    int c = 0;
    while (c < 64 && (used >> c & 1u)) ++c;
    PDAMP_REQUIRE(c < 64, "structure: element colouring needs more than 64 colours (element {})", e);
    colour[e] = c;
    n_colours = std::max(n_colours, c + 1);
    for (const std::int32_t n : mesh_.hexes[e]) node_colours[n] |= std::uint64_t{1} << c;
  }
  colour_offsets_.assign(n_colours + 1, 0);
  for (const int c : colour) ++colour_offsets_[c + 1];
  std::partial_sum(colour_offsets_.begin(), colour_offsets_.end(), colour_offsets_.begin());
  coloured_elements_.resize(n_elements);
  std::vector<std::int32_t> cursor(colour_offsets_.begin(), colour_offsets_.end() - 1);
  for (std::int32_t e = 0; e < n_elements; ++e) coloured_elements_[cursor[colour[e]]++] = e;
}

void StructuralModel::build_pattern() {
  // Node adjacency through elements, sorted.
  std::vector<std::vector<std::int32_t>> adjacent(n_nodes());
  for (const Hex8Nodes& hex : mesh_.hexes)
    for (const std::int32_t a : hex)
      for (const std::int32_t b : hex) adjacent[a].push_back(b);
  node_mass_offsets_.assign(n_nodes() + 1, 0);
  for (std::int32_t n = 0; n < n_nodes(); ++n) {
    auto& list = adjacent[n];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    node_mass_offsets_[n + 1] = node_mass_offsets_[n] + static_cast<std::int32_t>(list.size());
    node_mass_columns_.insert(node_mass_columns_.end(), list.begin(), list.end());
  }
  node_mass_values_.assign(node_mass_columns_.size(), 0.0);

  // Lower triangle on the free DOFs: column q = free(3 B + k), rows p >= q among the adjacent nodes' DOFs.
  // Free numbering follows node order, so the rows come out sorted.
  pattern_.n = n_free_dofs();
  pattern_.col_offsets.assign(pattern_.n + 1, 0);
  pattern_.row_indices.clear();
  for (std::int32_t q = 0; q < pattern_.n; ++q) {
    const std::int32_t node = free_to_full_[q] / 3;
    for (const std::int32_t other : adjacent[node])
      for (int i = 0; i < 3; ++i) {
        const std::int32_t p = full_to_free_[3 * other + i];
        if (p >= q) pattern_.row_indices.push_back(p);
      }
    pattern_.col_offsets[q + 1] = static_cast<std::int32_t>(pattern_.row_indices.size());
  }

  scatter_.assign(static_cast<std::size_t>(n_elements()) * 576, -1);
  for (std::int32_t e = 0; e < n_elements(); ++e) {
    const Hex8Nodes& hex = mesh_.hexes[e];
    for (int r = 0; r < 24; ++r) {
      const std::int32_t pr = full_to_free_[3 * hex[r / 3] + r % 3];
      if (pr < 0) continue;
      for (int c = 0; c < 24; ++c) {
        const std::int32_t pc = full_to_free_[3 * hex[c / 3] + c % 3];
        if (pc < 0 || pr < pc) continue;
        const auto begin = pattern_.row_indices.begin() + pattern_.col_offsets[pc];
        const auto end = pattern_.row_indices.begin() + pattern_.col_offsets[pc + 1];
        const auto it = std::lower_bound(begin, end, pr);
        scatter_[static_cast<std::size_t>(e) * 576 + r * 24 + c] =
            static_cast<std::int32_t>(it - pattern_.row_indices.begin());
      }
    }
  }
}

void StructuralModel::build_mass_and_loads() {
  const double rho = params_.material.density;
  std::vector<Hex8ScalarMass> masses;
  for (const Hex8Geometry& g : geometries_) masses.push_back(hex8_scalar_mass(g, rho));
  mass_values_.assign(pattern_.n_nonzeros(), 0.0);
  for (std::int32_t e = 0; e < n_elements(); ++e) {
    const Hex8ScalarMass& m = masses[element_geometry_[e]];
    const Hex8Nodes& hex = mesh_.hexes[e];
    const std::int32_t* map = &scatter_[static_cast<std::size_t>(e) * 576];
    for (int a = 0; a < 8; ++a)
      for (int b = 0; b < 8; ++b) {
        for (int i = 0; i < 3; ++i) {
          const int pos = map[(3 * a + i) * 24 + 3 * b + i];
          if (pos >= 0) mass_values_[pos] += m(a, b);
        }
        // node-level mass
        const auto begin = node_mass_columns_.begin() + node_mass_offsets_[hex[a]];
        const auto end = node_mass_columns_.begin() + node_mass_offsets_[hex[a] + 1];
        node_mass_values_[std::lower_bound(begin, end, hex[b]) - node_mass_columns_.begin()] += m(a, b);
      }
  }

  for (std::size_t k = 0; k < params_.surface_loads.size(); ++k) {
    const SurfaceLoad& load = params_.surface_loads[k];
    std::vector<double> f(n_full_dofs(), 0.0);
    for (const Quad4Face& face : mesh_.face_set(load.face_set)) {
      std::array<Vec3, 4> X;
      for (int a = 0; a < 4; ++a) X[a] = mesh_.nodes[face.nodes[a]];
      const auto fp = quad4_pressure_load(X, load.pressure);
      const auto ft = quad4_traction_load(X, load.traction);
      for (int a = 0; a < 4; ++a)
        for (int i = 0; i < 3; ++i) f[3 * face.nodes[a] + i] += fp[a][i] + ft[a][i];
    }
    surface_load_vectors_.push_back(std::move(f));
  }
  gravity_vector_.assign(n_full_dofs(), 0.0);
  if (params_.gravity != Vec3{}) {
    for (std::int32_t n = 0; n < n_nodes(); ++n) {
      double lumped = 0.0;  // row sum of the consistent mass: int rho N_n dV
      for (std::int32_t p = node_mass_offsets_[n]; p < node_mass_offsets_[n + 1]; ++p)
        lumped += node_mass_values_[p];
      for (int i = 0; i < 3; ++i) gravity_vector_[3 * n + i] = lumped * params_.gravity[i];
    }
  }
}

double StructuralModel::total_mass() const {
  return std::accumulate(node_mass_values_.begin(), node_mass_values_.end(), 0.0);
}

void StructuralModel::internal_force(std::span<const double> d, std::span<double> f, double* strain_energy,
                                     InternalForceWorkspace& workspace) const {
  const std::int32_t n_elements = mesh_.n_elements();
  workspace.element_force.resize(static_cast<std::size_t>(n_elements) * 24);
  workspace.element_energy.resize(n_elements);
  double* element_force = workspace.element_force.data();
  double* element_energy = workspace.element_energy.data();
  const double lambda = params_.material.lame_lambda();
  const double mu = params_.material.lame_mu();
  const std::int32_t n_batches = static_cast<std::int32_t>(batches_.size());
  // Small models run serially: a parallel region costs more than it saves (and much more when the
  // cores are shared).
#pragma omp parallel if (n_batches >= 64)
  {
    Hex8BatchData data;
#pragma omp for schedule(static)
    for (std::int32_t b = 0; b < n_batches; ++b) {
      const Batch& batch = batches_[b];
      for (int l = 0; l < n_hex8_lanes; ++l) {
        if (l < batch.n_elements) {
          const Hex8Nodes& hex = mesh_.hexes[batch.elements[l]];
          for (int a = 0; a < 8; ++a)
            for (int i = 0; i < 3; ++i) data.u[a][i][l] = d[3 * hex[a] + i];
        } else {
          for (int a = 0; a < 8; ++a)
            for (int i = 0; i < 3; ++i) data.u[a][i][l] = 0.0;
        }
      }
      hex8_internal_force_batch(geometry_batches_[batch.geometry_batch], lambda, mu, data);
      for (int l = 0; l < batch.n_elements; ++l) {
        double* fe = element_force + static_cast<std::size_t>(batch.elements[l]) * 24;
        for (int a = 0; a < 8; ++a)
          for (int i = 0; i < 3; ++i) fe[3 * a + i] = data.force[a][i][l];
        element_energy[batch.elements[l]] = data.strain_energy[l];
      }
    }
#pragma omp for schedule(static)
    for (std::int32_t n = 0; n < n_nodes(); ++n) {
      double sum[3] = {0.0, 0.0, 0.0};
      for (std::int32_t p = node_incidence_offsets_[n]; p < node_incidence_offsets_[n + 1]; ++p) {
        const double* fe = element_force + static_cast<std::size_t>(node_incidence_[p] / 8) * 24 +
                           3 * (node_incidence_[p] % 8);
        sum[0] += fe[0], sum[1] += fe[1], sum[2] += fe[2];
      }
      f[3 * n] = sum[0], f[3 * n + 1] = sum[1], f[3 * n + 2] = sum[2];
    }
  }
  if (strain_energy) *strain_energy = std::accumulate(element_energy, element_energy + n_elements, 0.0);
}

void StructuralModel::internal_force_reference(std::span<const double> d, std::span<double> f,
                                               double* strain_energy) const {
  std::fill(f.begin(), f.end(), 0.0);
  double energy = 0.0;
  for (std::int32_t e = 0; e < n_elements(); ++e) {
    const Hex8Nodes& hex = mesh_.hexes[e];
    Hex8Vector u;
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i) u[3 * a + i] = d[3 * hex[a] + i];
    const Hex8Result r = hex8_internal_force_reference(mesh_.element_coordinates(e), params_.material, u);
    for (int a = 0; a < 8; ++a)
      for (int i = 0; i < 3; ++i) f[3 * hex[a] + i] += r.force[3 * a + i];
    energy += r.strain_energy;
  }
  if (strain_energy) *strain_energy = energy;
}

void StructuralModel::add_tangent(std::span<const double> d, double scale, std::span<double> values) const {
  const double lambda = params_.material.lame_lambda();
  const double mu = params_.material.lame_mu();
  const int n_colours = static_cast<int>(colour_offsets_.size()) - 1;
  for (int c = 0; c < n_colours; ++c) {
#pragma omp parallel if (colour_offsets_[c + 1] - colour_offsets_[c] >= 64)
    {
      Hex8Vector u, force;
      Hex8Matrix K;
#pragma omp for schedule(static)
      for (std::int32_t k = colour_offsets_[c]; k < colour_offsets_[c + 1]; ++k) {
        const std::int32_t e = coloured_elements_[k];
        const Hex8Nodes& hex = mesh_.hexes[e];
        for (int a = 0; a < 8; ++a)
          for (int i = 0; i < 3; ++i) u[3 * a + i] = d[3 * hex[a] + i];
        hex8_internal_force(geometries_[element_geometry_[e]], lambda, mu, u, force, &K, nullptr);
        const std::int32_t* map = &scatter_[static_cast<std::size_t>(e) * 576];
        for (int r = 0; r < 24; ++r)
          for (int col = 0; col < 24; ++col) {
            const std::int32_t pos = map[r * 24 + col];
            if (pos >= 0) values[pos] += scale * K(r, col);
          }
      }
    }
  }
}

void StructuralModel::apply_mass(std::span<const double> x, std::span<double> y) const {
#pragma omp parallel for schedule(static) if (n_nodes() >= 4096)
  for (std::int32_t n = 0; n < n_nodes(); ++n) {
    double sum[3] = {0.0, 0.0, 0.0};
    for (std::int32_t p = node_mass_offsets_[n]; p < node_mass_offsets_[n + 1]; ++p) {
      const double m = node_mass_values_[p];
      const std::int32_t c = node_mass_columns_[p];
      sum[0] += m * x[3 * c], sum[1] += m * x[3 * c + 1], sum[2] += m * x[3 * c + 2];
    }
    y[3 * n] = sum[0], y[3 * n + 1] = sum[1], y[3 * n + 2] = sum[2];
  }
}

void StructuralModel::external_force(double t, std::span<double> f) const {
  std::copy(gravity_vector_.begin(), gravity_vector_.end(), f.begin());
  for (std::size_t k = 0; k < surface_load_vectors_.size(); ++k) {
    const double factor = params_.surface_loads[k].curve(t);
    if (factor == 0.0) continue;
    const auto& v = surface_load_vectors_[k];
    for (std::size_t i = 0; i < v.size(); ++i) f[i] += factor * v[i];
  }
}

void StructuralModel::gather_free(std::span<const double> full, std::span<double> free) const {
  for (std::size_t q = 0; q < free_to_full_.size(); ++q) free[q] = full[free_to_full_[q]];
}

void StructuralModel::scatter_free(std::span<const double> free, std::span<double> full) const {
  std::fill(full.begin(), full.end(), 0.0);
  for (std::size_t q = 0; q < free_to_full_.size(); ++q) full[free_to_full_[q]] = free[q];
}

std::vector<double> linear_static_displacement(const StructuralModel& model, std::span<const double> f) {
  PDAMP_REQUIRE(static_cast<std::int32_t>(f.size()) == model.n_full_dofs(),
                "structure: load vector of size {}, expected {}", f.size(), model.n_full_dofs());
  std::vector<double> stiffness(model.pattern().n_nonzeros(), 0.0);
  const std::vector<double> zero(model.n_full_dofs(), 0.0);
  model.add_tangent(zero, 1.0, stiffness);
  std::vector<double> rhs(model.n_free_dofs());
  model.gather_free(f, rhs);
  SparseCholesky factor(model.pattern());
  factor.factorize(stiffness.data());
  factor.solve(rhs.data(), rhs.data());
  std::vector<double> d(model.n_full_dofs());
  model.scatter_free(rhs, d);
  return d;
}

}  // namespace pdamp::fem
