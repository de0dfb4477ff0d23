// Random sources of the IB port. The numpy-compatible one follows numpy's legacy
// C code (legacy-distributions.c, distributions.c) step by step, because the point
// of it is bit-identical streams, not just the same distributions.
#include "plants/ib/ib_random.hpp"

#include <cmath>
#include <string>

#include "plants/random.hpp"

namespace fuzzyrl::plants {

const char* ib_draw_kind_name(IbDrawKind kind) {
  switch (kind) {
    case IbDrawKind::kRandInt: return "RandInt";
    case IbDrawKind::kUniform: return "U";
    case IbDrawKind::kExponential: return "Exp";
    case IbDrawKind::kBernoulli: return "Bern";
    case IbDrawKind::kNormal: return "N";
    case IbDrawKind::kStdNormal: return "Z";
  }
  return "?";
}

// ---- numpy legacy RandomState ----------------------------------------------------

void IbNumpyRandom::seed_with(std::uint32_t seed) {
  mt_.seed(seed);
  has_gauss_ = false;
  gauss_ = 0.0;
}

// numpy's random_double (legacy): 27 + 26 bits of two consecutive words.
double IbNumpyRandom::uniform() {
  const std::uint32_t a = static_cast<std::uint32_t>(mt_()) >> 5;
  const std::uint32_t b = static_cast<std::uint32_t>(mt_()) >> 6;
  return (a * 67108864.0 + b) / 9007199254740992.0;
}

double IbNumpyRandom::exponential(double scale) { return scale * (-std::log(1.0 - uniform())); }

namespace {

// Marsaglia's polar method, numpy's legacy_gauss arithmetic exactly: returns one
// standard normal and stores the second of the pair in *second (both generators cache it).
template <class Uniform>
double polar_gauss_pair(Uniform&& uniform, double* second) {
  double x1 = 0.0;
  double x2 = 0.0;
  double r2 = 0.0;
  do {
    x1 = 2.0 * uniform() - 1.0;
    x2 = 2.0 * uniform() - 1.0;
    r2 = x1 * x1 + x2 * x2;
  } while (r2 >= 1.0 || r2 == 0.0);
  const double f = std::sqrt(-2.0 * std::log(r2) / r2);
  *second = f * x1;
  return f * x2;
}

}  // namespace

// legacy_gauss: Marsaglia's polar method; the second value of a pair is cached.
double IbNumpyRandom::gauss() {
  if (has_gauss_) {
    has_gauss_ = false;
    const double cached = gauss_;
    gauss_ = 0.0;
    return cached;
  }
  const double value = polar_gauss_pair([this] { return uniform(); }, &gauss_);
  has_gauss_ = true;
  return value;
}

double IbNumpyRandom::normal(double mean, double sd) { return mean + sd * gauss(); }

// legacy binomial(1, q): inversion on min(q, 1-q), mirrored for q > 0.5. With n = 1
// the search bound is 1, so a value of u within rounding of 1 restarts the search.
int IbNumpyRandom::bernoulli(double q) {
  const double pp = q <= 0.5 ? q : 1.0 - q;
  const double qq = 1.0 - pp;
  const double qn = std::exp(std::log(qq));
  int x = 0;
  double px = qn;
  double u = uniform();
  while (u > px) {
    ++x;
    if (x > 1) {
      x = 0;
      px = qn;
      u = uniform();
    } else {
      u -= px;
      px = (pp * px) / qq;  // ((n - x + 1) * p * px) / (x * q) with n = x = 1
    }
  }
  return q <= 0.5 ? x : 1 - x;
}

// legacy randint (int64 dtype): masked rejection on 32-bit words.
int IbNumpyRandom::rand_int(int low, int high) {
  const std::uint32_t range = static_cast<std::uint32_t>(high - low - 1);
  if (range == 0) return low;
  std::uint32_t mask = range;
  mask |= mask >> 1;
  mask |= mask >> 2;
  mask |= mask >> 4;
  mask |= mask >> 8;
  mask |= mask >> 16;
  std::uint32_t value = 0;
  do {
    value = static_cast<std::uint32_t>(mt_()) & mask;
  } while (value > range);
  return low + static_cast<int>(value);
}

// ---- own generator: xoshiro256++ ---------------------------------------------------

namespace {

constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }

}  // namespace

void IbFastRandom::seed_with(std::uint64_t seed) {
  // splitmix64 never yields four zero words, which xoshiro must avoid.
  SplitMix64Stream stream(seed);
  for (auto& word : s_) word = stream.next();
  has_gauss_ = false;
  gauss_ = 0.0;
}

std::uint64_t IbFastRandom::next64() {
  const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
  const std::uint64_t t = s_[1] << 17;
  s_[2] ^= s_[0];
  s_[3] ^= s_[1];
  s_[1] ^= s_[2];
  s_[0] ^= s_[3];
  s_[2] ^= t;
  s_[3] = rotl(s_[3], 45);
  return result;
}

double IbFastRandom::uniform() { return static_cast<double>(next64() >> 11) * 0x1.0p-53; }

double IbFastRandom::exponential(double scale) { return scale * (-std::log1p(-uniform())); }

int IbFastRandom::bernoulli(double q) { return uniform() < q ? 1 : 0; }

double IbFastRandom::gauss() {
  if (has_gauss_) {
    has_gauss_ = false;
    return gauss_;
  }
  const double value = polar_gauss_pair([this] { return uniform(); }, &gauss_);
  has_gauss_ = true;
  return value;
}

double IbFastRandom::normal(double mean, double sd) { return mean + sd * gauss(); }

// Lemire's multiply-shift on 32-bit words with rejection: unbiased, one draw
// almost always (ranges here fit in 32 bits).
int IbFastRandom::rand_int(int low, int high) {
  const std::uint64_t range = static_cast<std::uint32_t>(high - low);
  if (range <= 1) return low;
  const std::uint32_t threshold = static_cast<std::uint32_t>((0x100000000ULL - range) % range);
  while (true) {
    const std::uint64_t m = (next64() >> 32) * range;
    if (static_cast<std::uint32_t>(m) >= threshold) return low + static_cast<int>(m >> 32);
  }
}

// ---- replay -------------------------------------------------------------------------

double IbReplayRandom::pop(IbDrawKind wanted) {
  if (next_ >= draws_.size()) {
    throw IbReplayError("replay: the port asked for a " + std::string(ib_draw_kind_name(wanted)) +
                        " draw after all " + std::to_string(draws_.size()) + " recorded draws were used" +
                        (draws_.empty() ? std::string() : " (last one at step " + std::to_string(draws_.back().step) + ")"));
  }
  const IbDraw& draw = draws_[next_];
  if (draw.kind != wanted) {
    throw IbReplayError("replay: draw kind mismatch at step " + std::to_string(draw.step) + " (draw #" +
                        std::to_string(next_) + "): the port asked for " + ib_draw_kind_name(wanted) +
                        " but the recording has " + ib_draw_kind_name(draw.kind));
  }
  ++next_;
  return draw.value;
}

int IbReplayRandom::bernoulli(double /*q*/) {
  const double value = pop(IbDrawKind::kBernoulli);
  if (value != 0.0 && value != 1.0) {
    throw IbReplayError("replay: Bern draw #" + std::to_string(next_ - 1) + " at step " +
                        std::to_string(draws_[next_ - 1].step) + " is " + std::to_string(value) + ", not 0 or 1");
  }
  return static_cast<int>(value);
}

int IbReplayRandom::rand_int(int low, int high) {
  const double value = pop(IbDrawKind::kRandInt);
  if (value != std::floor(value) || value < low || value >= high) {
    throw IbReplayError("replay: RandInt draw #" + std::to_string(next_ - 1) + " at step " +
                        std::to_string(draws_[next_ - 1].step) + " is " + std::to_string(value) +
                        ", not an integer in [" + std::to_string(low) + ", " + std::to_string(high) + ")");
  }
  return static_cast<int>(value);
}

}  // namespace fuzzyrl::plants
