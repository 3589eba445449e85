#include "scenario/bed_cache.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <type_traits>
#include <vector>

#include "core/error.hpp"
#include "core/hash.hpp"

namespace pdamp::scenario {
namespace {

constexpr char kMagic[] = "pdamp bed 1\n";

template <class T>
void put(std::ofstream& out, const T& value) {
  static_assert(std::is_trivially_copyable_v<T>);
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));
}
template <class T>
void put_vector(std::ofstream& out, const std::vector<T>& v) {
  put(out, static_cast<std::uint64_t>(v.size()));
  out.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}

class Reader {
 public:
  Reader(std::ifstream& in, const std::string& path) : in_(in), path_(path) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    in_.read(reinterpret_cast<char*>(&value), sizeof(T));
    check();
    return value;
  }
  /// A column as save_bed writes it (its length, then its entries); `expected` checks the length unless it is
  /// kAnyLength.
  static constexpr std::uint64_t kAnyLength = ~std::uint64_t{0};
  template <class T>
  std::vector<T> get_vector(std::uint64_t expected = kAnyLength) {
    const auto n = get<std::uint64_t>();
    PDAMP_REQUIRE(expected == kAnyLength || n == expected,
                  "{}: a column of {} entries where {} were expected", path_, n, expected);
    std::vector<T> v(n);
    in_.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
    check();
    return v;
  }

 private:
  void check() const { PDAMP_REQUIRE(in_.good(), "{}: the saved bed is cut short", path_); }
  std::ifstream& in_;
  const std::string& path_;
};

}  // namespace

std::string deposition_key(const PackingParams& p) {
  const dem::SizeDistribution& d = p.distribution;
  const dem::ContactLaw law = p.deposition_law();
  const std::vector<double> targets = p.target_list();
  const double bed_target = std::isnan(p.bed_target) ? targets.back() : p.bed_target;
  const double dt = p.deposition_dt > 0.0 ? p.deposition_dt : p.params.dt;
  const double headroom = p.headroom > 0.0 ? p.headroom : 5.0 * d.d50;
  return fmt::format(
      "method {} deposition {} seed {}\n"
      "distribution {:.17g} {:.17g} {:.17g} {:.17g} density {:.17g}\n"
      "cavity {:.17g} {:.17g} {:.17g} bed_target {:.17g} headroom {:.17g}\n"
      "law {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g} {:.17g}\n"
      "dt {:.17g} skin {:.17g} gravity {:.17g} side_wall_friction {:.17g}\n"
      "rain_speed {:.17g} drop_height {:.17g} random_velocity {:.17g}\n"
      "rest_kinetic_energy {:.17g} rest_force_balance {:.17g} max_time {:.17g}\n",
      p.method == PackingMethod::fill ? "fill" : "settle",
      p.deposition == DepositionMethod::rain ? "rain" : "grid", p.seed, d.d50, d.sigma, d.r_min, d.r_max,
      p.params.density, p.cavity_size.x, p.cavity_size.y, p.cavity_size.z, bed_target, headroom,
      law.normal_stiffness, law.tangential_stiffness, law.damping_factor, law.friction, law.surface_energy,
      law.adhesion_distance, law.rolling_friction, dt, p.params.skin, p.gravity, p.wall_friction,
      p.rain_speed, p.drop_height, p.random_velocity, p.kinetic_energy_ratio, p.force_balance, p.max_time);
}

std::string bed_file_name(const std::string& key) {
  return fmt::format("bed_{:016x}.bin", Fnv1a().add(key).value());
}

void save_bed(const std::string& path, const std::string& key, const dem::ParticleStore& s,
              const dem::ContactState& state) {
  const std::string partial = fmt::format("{}.{}.part", path, ::getpid());
  {
    std::ofstream out(partial, std::ios::binary | std::ios::trunc);
    PDAMP_REQUIRE(out.good(), "{}: cannot write the bed", partial);
    out.write(kMagic, sizeof(kMagic) - 1);
    put(out, static_cast<std::uint64_t>(key.size()));
    out.write(key.data(), static_cast<std::streamsize>(key.size()));
    put(out, static_cast<std::uint64_t>(s.size()));
    put_vector(out, s.position);
    put_vector(out, s.velocity);
    put_vector(out, s.angular_velocity);
    put_vector(out, s.force);
    put_vector(out, s.torque);
    put_vector(out, s.radius);
    put_vector(out, s.mass);
    put_vector(out, s.inverse_mass);
    put_vector(out, s.inverse_inertia);
    put_vector(out, s.id);
    put_vector(out, s.kinematic);
    put(out, state.time);
    put(out, state.step_count);
    put_vector(out, state.pairs);
    put_vector(out, state.walls);
    put_vector(out, state.bodies);
    PDAMP_REQUIRE(out.good(), "{}: writing the bed failed", partial);
  }
  std::filesystem::rename(partial, path);
}

bool load_bed(const std::string& path, const std::string& key, dem::ParticleStore& particles,
              dem::ContactState& state) {
  std::ifstream in(path, std::ios::binary);
  if (!in.good()) return false;
  std::string magic(sizeof(kMagic) - 1, '\0');
  in.read(magic.data(), static_cast<std::streamsize>(magic.size()));
  if (!in.good() || magic != kMagic) return false;
  Reader r(in, path);
  const auto key_size = r.get<std::uint64_t>();
  if (key_size != key.size()) return false;
  std::string saved(key_size, '\0');
  in.read(saved.data(), static_cast<std::streamsize>(key_size));
  if (!in.good() || saved != key) return false;
  const auto n = r.get<std::uint64_t>();
  dem::ParticleStore s;
  s.position = r.get_vector<Vec3>(n);
  s.velocity = r.get_vector<Vec3>(n);
  s.angular_velocity = r.get_vector<Vec3>(n);
  s.force = r.get_vector<Vec3>(n);
  s.torque = r.get_vector<Vec3>(n);
  s.radius = r.get_vector<double>(n);
  s.mass = r.get_vector<double>(n);
  s.inverse_mass = r.get_vector<double>(n);
  s.inverse_inertia = r.get_vector<double>(n);
  s.id = r.get_vector<std::uint64_t>(n);
  s.kinematic = r.get_vector<std::uint8_t>(n);
  dem::ContactState c;
  c.time = r.get<double>();
  c.step_count = r.get<std::int64_t>();
  c.pairs = r.get_vector<dem::ContactState::Pair>();
  c.walls = r.get_vector<dem::ContactState::Wall>();
  c.bodies = r.get_vector<dem::ContactState::Body>(n);
  particles = std::move(s);
  state = std::move(c);
  return true;
}

}  // namespace pdamp::scenario
