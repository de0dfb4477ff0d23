// make_plant(): the plants by name, each with its default configuration.
#include <stdexcept>

#include "plants/cartpole/cartpole_plant.hpp"
#include "plants/ib/ib_plant.hpp"
#include "plants/plant.hpp"

namespace fuzzyrl::plants {

std::unique_ptr<Plant> make_plant(const std::string& name) {
  if (name == "cartpole") return make_cartpole_plant();
  if (name == "ib") return make_ib_plant();
  throw std::invalid_argument("unknown plant '" + name + "' (known: cartpole, ib)");
}

}  // namespace fuzzyrl::plants
