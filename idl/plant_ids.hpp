#pragma once
// The plant id that Observation and Action samples carry (fuzzyrl.idl's kPlant*): the
// one mapping the plant nodes and the controller share. A plant without an id is
// refused, so no node sends a new plant's samples under another plant's id, and no
// controller expects id 0 and drops every observation.
//
// Thread contract: a pure function; throws std::invalid_argument (configuration time).
#include <cstdint>
#include <stdexcept>
#include <string>

#include "idl/fuzzyrl.h"

namespace fuzzyrl::dds {

inline std::uint32_t plant_wire_id(const std::string& plant) {
  if (plant == "cartpole") return msg::kPlantCartpole;
  if (plant == "ib") return msg::kPlantIb;
  if (plant == "mountaincar") return msg::kPlantMountainCar;
  throw std::invalid_argument("plant '" + plant + "' has no wire id in idl/fuzzyrl.idl (known: cartpole, ib, mountaincar)");
}

}  // namespace fuzzyrl::dds
