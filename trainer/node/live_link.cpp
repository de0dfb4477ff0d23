#include "trainer/node/live_link.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

#include "plants/dataset/dataset.hpp"
#include "trainer/node/run_files.hpp"

namespace fuzzyrl::trainer {

std::pair<std::size_t, std::size_t> write_transitions(const plants::Plant& plant,
                                                      const std::map<std::uint64_t, ObsRecord>& obs,
                                                      const std::map<std::uint64_t, ActRecord>& acts,
                                                      const std::set<std::uint64_t>& versions, const std::string& path,
                                                      const ObservationBox* box) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw std::runtime_error("cannot write '" + path + "'");
  const auto cols = plants::dataset_columns(plant);
  for (std::size_t i = 0; i < cols.size(); ++i) out << (i ? "," : "") << cols[i];
  out << "\n";
  const std::size_t n_obs = plant.observation_names().size();
  const std::size_t n_act = plant.action_names().size();
  std::size_t rows = 0, trajs = 0, step = 0;
  std::optional<std::uint64_t> prev_seq;
  for (const auto& [seq, o] : obs) {
    const auto next = obs.find(seq + 1);
    const auto act = acts.find(seq);
    if (next == obs.end() || act == acts.end()) continue;
    const ActRecord& a = act->second;
    if (!versions.count(a.version) || a.hold || a.values.size() < n_act) continue;
    if (next->second.episode != o.episode || o.values.size() < n_obs || next->second.values.size() < n_obs) continue;
    if (box) {
      bool inside = true;
      for (std::size_t j = 0; j < n_obs && j < box->size(); ++j) {
        for (const double x : {o.values[j], next->second.values[j]})
          inside = inside && x >= (*box)[j].first && x <= (*box)[j].second;
      }
      if (!inside) continue;
    }
    bool finite = std::isfinite(next->second.reward);
    for (std::size_t j = 0; j < n_obs; ++j)
      finite = finite && std::isfinite(o.values[j]) && std::isfinite(next->second.values[j]);
    for (std::size_t j = 0; j < n_act; ++j) finite = finite && std::isfinite(a.values[j]);
    if (!finite) continue;
    if (!prev_seq || *prev_seq + 1 != seq) {
      ++trajs;
      step = 0;
    }
    out << (trajs - 1) << "," << step;
    for (std::size_t j = 0; j < n_obs; ++j) out << "," << num(o.values[j]);
    for (std::size_t j = 0; j < n_act; ++j) out << "," << num(a.values[j]);
    for (std::size_t j = 0; j < n_obs; ++j) out << "," << num(next->second.values[j]);
    out << "," << num(next->second.reward) << "\n";
    ++rows;
    ++step;
    prev_seq = seq;
  }
  if (!out) throw std::runtime_error("write failed: '" + path + "'");
  return {rows, trajs};
}

}  // namespace fuzzyrl::trainer
