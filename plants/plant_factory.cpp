// make_plant(): the plants by name.
#include <stdexcept>

#include "plants/plant.hpp"

namespace fuzzyrl::plants {

std::unique_ptr<Plant> make_plant(const std::string& name) {
  throw std::invalid_argument("unknown plant '" + name + "' (known: cartpole, ib)");
}

}  // namespace fuzzyrl::plants
