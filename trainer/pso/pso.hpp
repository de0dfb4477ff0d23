#pragma once
// A general bounded-box particle swarm optimiser (maximisation), the search engine
// of FPSRL (paper section 2.3), of PSO-P labelling and of FGPRL's final tuning.
//
// Update (Clerc and Kennedy's constricted swarm, written in its inertia form):
//   v <- w v + c1 r1 (y_i - x) + c2 r2 (l_i - x),  r1, r2 ~ U[0, 1) per dimension,
//   v <- clamp(v, -vmax_d, vmax_d),  vmax_d = velocity_fraction * (high_d - low_d),
//   x <- x + v,
// with w = 0.7298 and c1 = c2 = 1.49618 by default (chi = 0.7298 for phi = 4.1).
// y_i is particle i's personal best, l_i the best personal best in its
// neighbourhood: the whole swarm (star, "gbest") or the ring i - r .. i + r (lbest).
// Neighbourhood bests are updated synchronously, after the whole swarm has been
// evaluated, so the result does not depend on the order of evaluation.
//
// Boundary rule ("absorbing walls"): a coordinate that leaves [low_d, high_d] is set
// to the wall it crossed and that velocity component is set to 0. Every evaluated
// position therefore lies inside the box (the fitness is never asked about an
// infeasible point), and a particle does not keep pushing against a wall in the
// following iterations; the pull of y_i and l_i can bring it back at once.
//
// Budget: one "iteration" is one evaluation of the whole swarm (the first one is the
// initial swarm), so evaluations = particles x iterations. The run stops at the first
// of: max_iterations, max_evaluations (never exceeded: an iteration that would
// exceed it is not started), max_seconds of wall time (checked after each
// iteration). A limit of 0 means "no limit", but at least one must be set.
//
// Fitness: one batch callback per iteration receives all positions (row-major,
// particles x dimension) and fills one value per particle; it may use any number of
// threads. A non-finite fitness (NaN, -inf) never becomes a personal best.
// On entry each value holds that particle's personal best (its floor; -inf before it
// has one, and when the bests themselves are rescored). A value that does not beat
// the floor changes nothing in the swarm but the curve's mean, so a callback may stop
// scoring a position as soon as it is certain not to beat it and write -inf (the
// fitness engine's floors, trainer/fitness/fitness.hpp); callbacks that ignore the
// entry values are unaffected.
//
// Randomness: particle i draws from its own stream, seeded from the master seed and
// i (SplitMix64), never from a global generator. The same seed, bounds, config and
// fitness give the same run bit for bit, whatever the callback does with threads.
//
// Thread contract: pso_maximize() runs on the calling thread and calls the fitness
// callback from that thread only; it allocates (not real-time code).
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace fuzzyrl::trainer {

enum class PsoTopology { kRing, kStar };

// Parses "ring" / "star"; throws std::invalid_argument for anything else.
PsoTopology parse_topology(const std::string& name);
const char* topology_name(PsoTopology topology);

struct PsoConfig {
  std::size_t particles = 100;
  PsoTopology topology = PsoTopology::kRing;
  std::size_t ring_radius = 1;      // ring: neighbours on each side (1 gives i-1, i, i+1)
  double inertia = 0.7298;          // w (the constriction factor chi)
  double c1 = 1.49618;              // cognitive weight (towards the personal best)
  double c2 = 1.49618;              // social weight (towards the neighbourhood best)
  double velocity_fraction = 0.5;   // vmax_d as a fraction of the box width
  std::uint64_t seed = 1;
  std::size_t max_iterations = 100;  // swarm evaluations, the initial one included; 0 = no limit
  std::uint64_t max_evaluations = 0;  // 0 = no limit
  double max_seconds = 0.0;           // wall time; 0 = no limit
  std::size_t progress_every = 0;     // a progress line on stderr every N iterations; 0 = quiet
  std::string progress_label = "pso";
};

// The search box. Both vectors have the problem's dimension; low_d < high_d.
struct PsoBounds {
  std::vector<double> low;
  std::vector<double> high;
  std::size_t dimension() const { return low.size(); }
};

// positions: particles x dimension, row-major. fitness: one value per particle
// (larger is better).
using PsoBatchFitness = std::function<void(std::span<const double> positions, std::span<double> fitness)>;

struct PsoCurvePoint {
  std::size_t iteration = 0;      // 1 = the initial swarm
  std::uint64_t evaluations = 0;  // cumulative
  double seconds = 0.0;           // wall time since the start
  double best = 0.0;              // best fitness found so far
  double mean = 0.0;              // mean finite fitness of this iteration's swarm (pruned ones not counted)
};

enum class PsoStop { kIterations, kEvaluations, kSeconds };
const char* stop_name(PsoStop stop);

struct PsoResult {
  std::vector<double> best_position;
  double best_fitness = 0.0;
  std::uint64_t evaluations = 0;
  std::size_t iterations = 0;
  double seconds = 0.0;
  PsoStop stop = PsoStop::kIterations;
  std::vector<PsoCurvePoint> curve;  // one point per iteration
};

// A swarm kept between calls, so that a search in rounds (a publish check after
// each, as the trainer node does) is one continuing swarm rather than a restart per
// round: a restart keeps only the best position and loses the others' personal
// bests and velocities, and measured on the cart-pole it stalls far above where one
// continuing swarm gets with the same budget (docs/notes/node.md).
// Empty until a pso_maximize() call fills it. Not copyable (move only).
class PsoSwarmState {
 public:
  PsoSwarmState();
  ~PsoSwarmState();
  PsoSwarmState(PsoSwarmState&&) noexcept;
  PsoSwarmState& operator=(PsoSwarmState&&) noexcept;
  bool empty() const { return swarm_ == nullptr; }
  std::size_t iterations() const;  // swarm evaluations over all calls so far
  // The objective changed (the trainer retrained its world model): the next call
  // scores every personal best again (one extra swarm evaluation) before moving on.
  void rescore() { rescore_ = true; }

  struct Swarm;  // defined in pso.cpp

 private:
  friend struct PsoAccess;
  std::unique_ptr<Swarm> swarm_;
  bool rescore_ = false;
};

// Maximises `fitness` over the box. `initial_positions` (optional, row-major,
// k x dimension with k <= particles) seeds the first k particles, clamped into the
// box; the others start uniformly at random. Initial velocities are
// (u - x) / 2 for a uniform random point u of the box.
// Throws std::invalid_argument for an empty or inverted box, non-finite bounds, no
// particles, no stopping limit, a budget smaller than one swarm, or initial
// positions of the wrong size.
//
// With `state`: an empty state starts a swarm as above and keeps it there on return;
// a filled one (same particles and dimension, else std::invalid_argument) continues
// that swarm: it moves once, then iterates under this call's limits, and
// initial_positions and config.seed are ignored (the particles' streams go on). The
// result's iterations, evaluations and curve count this call only; best_fitness is
// the swarm's best over all calls. A search split into calls of k iterations is the
// same swarm, bit for bit, as one call of the summed iterations.
PsoResult pso_maximize(const PsoBounds& bounds, const PsoBatchFitness& fitness, const PsoConfig& config,
                       std::span<const double> initial_positions = {}, PsoSwarmState* state = nullptr);

// Writes the best-so-far curve as CSV: iteration,evaluations,seconds,best,mean.
// Throws std::runtime_error naming the path if it cannot be written.
void write_curve_csv(const std::string& path, const std::vector<PsoCurvePoint>& curve);

}  // namespace fuzzyrl::trainer
