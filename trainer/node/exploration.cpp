#include "trainer/node/exploration.hpp"

#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>
#include <vector>

#include "plants/registry.hpp"

namespace fuzzyrl::trainer {

namespace {

policy::Policy lattice_policy(const std::string& plant, std::uint64_t seed, std::uint64_t version) {
  constexpr int kLattice = 62;
  constexpr double kSpacing = 0.2;  // rad/s
  constexpr double kAlpha = 3.0;
  constexpr double kWall = 2.5;     // m/s
  constexpr double kWallSigma = 0.3;
  constexpr double kWallLevel = 0.8;

  // Stratified levels in a seeded order (own Fisher-Yates on mt19937_64, no std::
  // distributions, so every machine gives the same policy).
  std::vector<double> levels(kLattice);
  for (int i = 0; i < kLattice; ++i) levels[i] = -1.0 + (2.0 * i + 1.0) / kLattice;
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ULL);
  for (int i = kLattice - 1; i > 0; --i) {
    const auto j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
    std::swap(levels[i], levels[j]);
  }

  policy::RuleBase base;
  base.action = "force";
  base.alpha = kAlpha;
  for (int i = 0; i < kLattice; ++i) {
    policy::Rule r;
    r.dims.push_back({"theta_dot", (i - (kLattice - 1) / 2.0) * kSpacing, kSpacing / 6.0});
    r.output = std::atanh(levels[i]) / kAlpha;
    base.rules.push_back(r);
  }
  for (const double sign : {1.0, -1.0}) {
    policy::Rule r;
    r.dims.push_back({"rho_dot", sign * kWall, kWallSigma});
    r.output = -sign * std::atanh(kWallLevel) / kAlpha;
    base.rules.push_back(r);
  }
  policy::Policy p;
  p.plant = plant;
  p.version = version;
  p.rule_bases.push_back(base);
  p.provenance_json = R"({"method":"exploration","seed":)" + std::to_string(seed) + "}";
  return p;
}

}  // namespace

ExplorationKind parse_exploration(const std::string& name) {
  if (name == "uniform") return ExplorationKind::kUniform;
  if (name == "lattice") return ExplorationKind::kLattice;
  throw std::invalid_argument("exploration must be uniform or lattice, got '" + name + "'");
}

const char* exploration_name(ExplorationKind kind) { return kind == ExplorationKind::kLattice ? "lattice" : "uniform"; }

policy::Policy exploration_policy(const std::string& plant, ExplorationKind kind, std::uint64_t seed,
                                  std::uint64_t version) {
  const plants::PlantInfo& info = plants::plant_info(plant);
  if (!info.observation_is_state) {
    throw std::invalid_argument("exploration policy: plant '" + plant +
                                "' has none (its observations do not restart it, so they make no data set; give --data)");
  }
  if (kind == ExplorationKind::kUniform) return policy::uniform_random_policy(plant, seed, version);
  const policy::PlantSpec* spec = policy::find_plant_spec(plant);
  if (spec == nullptr || spec->input_index("theta_dot") < 0 || spec->input_index("rho_dot") < 0) {
    throw std::invalid_argument("exploration lattice: plant '" + plant + "' has no theta_dot and rho_dot to set levels of");
  }
  return lattice_policy(plant, seed, version);
}

std::string exploration_note(ExplorationKind kind) {
  if (kind == ExplorationKind::kLattice) return "theta_dot lattice of random levels (exploration.hpp)";
  return "uniformly random actions, drawn by the controller (policy kind uniform_random)";
}

}  // namespace fuzzyrl::trainer
