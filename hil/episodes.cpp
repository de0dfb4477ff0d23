#include "hil/episodes.hpp"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "plants/dataset/dataset.hpp"
#include "plants/ib/ib_plant.hpp"
#include "plants/random.hpp"

namespace fuzzyrl::hil {

std::uint64_t episode_seed(std::uint64_t master_seed, std::uint64_t episode) {
  return plants::splitmix64_nth(master_seed, episode);
}

std::unique_ptr<plants::Plant> make_hil_plant(const PlantChoice& choice) {
  if (choice.name == "ib") {
    return plants::make_ib_plant(plants::IbConfig{choice.ib_setpoint, choice.ib_stationary});
  }
  return plants::make_plant(choice.name);
}

void start_episode(const plants::Plant& plant, plants::PlantState& state,
                   const std::vector<std::vector<double>>& start_states, std::uint64_t master_seed,
                   std::uint64_t episode) {
  const std::uint64_t seed = episode_seed(master_seed, episode);
  if (start_states.empty()) {
    plant.reset(state, seed);
    return;
  }
  const auto& s = start_states[episode % start_states.size()];
  if (s.size() != plant.full_state_size()) {
    throw std::invalid_argument("start state " + std::to_string(episode % start_states.size()) + " has " +
                                std::to_string(s.size()) + " values; plant '" + plant.name() + "' needs " +
                                std::to_string(plant.full_state_size()));
  }
  plant.set_full_state(state, s, seed);
}

std::vector<double> parse_state(const std::string& text) {
  std::vector<double> out;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t comma = text.find(',', pos);
    const std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(v)) {
      throw std::invalid_argument("state entry " + std::to_string(out.size()) + " '" + item +
                                  "' is not a finite number (expected comma-separated values)");
    }
    out.push_back(v);
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return out;
}

std::vector<double> state_from_dataset(const plants::Plant& plant, const std::string& path, std::size_t row) {
  plants::Dataset data;
  try {
    data = plants::read_dataset(path);
  } catch (const std::exception& e) {
    throw std::invalid_argument(e.what());
  }
  if (data.plant != plant.name()) {
    throw std::invalid_argument(path + ": a data set of plant '" + data.plant + "', not '" + plant.name() + "'");
  }
  if (row >= data.rows) {
    throw std::invalid_argument(path + ": row " + std::to_string(row) + " requested, the file has " +
                                std::to_string(data.rows) + " data rows");
  }
  std::vector<double> state;
  for (const auto& name : plant.full_state_names()) {
    // IB rows carry the full state as full_<name>; the cart-pole's state is its observation.
    int col = data.column("full_" + name);
    if (col < 0) col = data.column(name);
    if (col < 0) throw std::invalid_argument(path + ": no column 'full_" + name + "' or '" + name + "'");
    state.push_back(data.at(row, col));
  }
  return state;
}

}  // namespace fuzzyrl::hil
