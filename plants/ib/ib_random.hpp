#pragma once
// Random sources of the Industrial Benchmark port (IB_SPEC.md §4 and Appendix A).
//
// The IB dynamics draw through IbRandom, an interface with the six operations of
// the reference, so the same model runs with:
//  - IbFastRandom: the port's own generator (xoshiro256++), for normal use;
//  - IbNumpyRandom: numpy's legacy RandomState (MT19937 + numpy's exact
//    distribution algorithms), which reproduces the reference's streams from the
//    reference's seed, so the port can be compared with the Python code run from
//    the same seed;
//  - IbReplayRandom: hands back recorded draws (the golden files) in order and
//    fails at once when the dynamics ask for a different kind of draw.
//
// Thread contract: a source is mutable state owned by one thread at a time. The
// generators never allocate and are real-time safe. IbReplayRandom throws
// IbReplayError on a mismatch (it is a test harness, not a hot path).
#include <array>
#include <cstddef>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace fuzzyrl::plants {

// The kinds of draw the IB makes, named as in IB_SPEC.md §4.
enum class IbDrawKind : std::uint8_t { kRandInt, kUniform, kExponential, kBernoulli, kNormal, kStdNormal };

// "RandInt", "U", "Exp", "Bern", "N", "Z".
const char* ib_draw_kind_name(IbDrawKind kind);

class IbRandom {
 public:
  virtual ~IbRandom() = default;
  // U(): uniform on [0, 1).
  virtual double uniform() = 0;
  // Exp(scale): exponential with mean `scale` (the value returned is already scaled).
  virtual double exponential(double scale) = 0;
  // Bern(q): 1 with probability q, else 0.
  virtual int bernoulli(double q) = 0;
  // N(mean, sd): the value mean + sd * gauss.
  virtual double normal(double mean, double sd) = 0;
  // Z(): standard normal.
  virtual double standard_normal() = 0;
  // RandInt(low, high): uniform integer in [low, high) (high excluded, like numpy).
  virtual int rand_int(int low, int high) = 0;
};

// numpy.random.RandomState(seed), legacy algorithms (IB_SPEC.md Appendix A):
// MT19937 seeded by init_genrand, 53-bit doubles from two 32-bit words, the polar
// Gaussian with its one-value cache, inversion Bernoulli, masked-rejection randint.
class IbNumpyRandom final : public IbRandom {
 public:
  // seed in [0, 2^32), as numpy accepts.
  explicit IbNumpyRandom(std::uint32_t seed = 0) { seed_with(seed); }
  // Re-seeds and clears the Gaussian cache, like numpy.random.seed(seed).
  void seed_with(std::uint32_t seed);

  double uniform() override;
  double exponential(double scale) override;
  int bernoulli(double q) override;
  double normal(double mean, double sd) override;
  double standard_normal() override { return gauss(); }
  int rand_int(int low, int high) override;

 private:
  double gauss();

  std::mt19937 mt_;  // std::mt19937(s) is exactly init_genrand(s) plus MT19937
  bool has_gauss_ = false;
  double gauss_ = 0.0;
};

// The port's own generator: xoshiro256++ seeded through splitmix64. Same
// distributions as the reference (Bernoulli by u < q, Gaussian by the polar method
// with a cache), different stream. About twice as fast as IbNumpyRandom.
class IbFastRandom final : public IbRandom {
 public:
  explicit IbFastRandom(std::uint64_t seed = 0) { seed_with(seed); }
  void seed_with(std::uint64_t seed);

  double uniform() override;
  double exponential(double scale) override;
  int bernoulli(double q) override;
  double normal(double mean, double sd) override;
  double standard_normal() override { return gauss(); }
  int rand_int(int low, int high) override;

 private:
  std::uint64_t next64();
  double gauss();

  std::array<std::uint64_t, 4> s_{};
  bool has_gauss_ = false;
  double gauss_ = 0.0;
};

// A recorded draw: its kind, its value (the output of the call) and where it came
// from (the `step` of the golden row), so a mismatch can say where it happened.
struct IbDraw {
  IbDrawKind kind;
  double value;
  long step;
};

// Thrown by IbReplayRandom when the dynamics ask for another kind of draw than the
// next recorded one, ask after the queue is empty, or a recorded value cannot be the
// result of the call (e.g. a Bernoulli outcome other than 0/1).
class IbReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class IbReplayRandom final : public IbRandom {
 public:
  explicit IbReplayRandom(std::vector<IbDraw> draws) : draws_(std::move(draws)) {}

  double uniform() override { return pop(IbDrawKind::kUniform); }
  double exponential(double /*scale*/) override { return pop(IbDrawKind::kExponential); }
  int bernoulli(double q) override;
  double normal(double /*mean*/, double /*sd*/) override { return pop(IbDrawKind::kNormal); }
  double standard_normal() override { return pop(IbDrawKind::kStdNormal); }
  int rand_int(int low, int high) override;

  std::size_t draws_left() const { return draws_.size() - next_; }
  std::size_t draws_used() const { return next_; }

 private:
  double pop(IbDrawKind wanted);

  std::vector<IbDraw> draws_;
  std::size_t next_ = 0;
};

}  // namespace fuzzyrl::plants
