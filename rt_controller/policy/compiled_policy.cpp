// CompiledPolicy: flat arrays, input names resolved once, evaluation without allocation.
#include "rt_controller/policy/compiled_policy.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>

#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::policy {
namespace {

// Below this sum of activations the plain weighted average loses precision to
// subnormals (or is 0/0): switch to the form relative to the most active rule.
constexpr double kMinActivationSum = 1e-290;

// The rule base of `policy` for `action` (validation guarantees exactly one).
const RuleBase& base_for(const Policy& policy, const std::string& action) {
  for (const RuleBase& base : policy.rule_bases) {
    if (base.action == action) return base;
  }
  throw std::logic_error("validated policy has no rule base for '" + action + "'");
}

// exp(x) for x <= 0 written so that the compiler vectorises loops calling it (libm's exp
// is an opaque scalar call): range reduction x = n ln2 + r, |r| <= ln2 / 2, a degree-13
// Taylor polynomial (truncation < 2e-16 relative), 2^n built in the exponent bits. Below
// -708 it returns exp(-708) ~ 3e-308 instead of a subnormal: such activations are
// negligible next to any other, and a block whose sum is that small takes the exact
// fallback. NaN stays NaN. Agrees with std::exp to a few ulp.
inline double exp_nonpositive(double x) {
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // ln 2 split for exact n * ln2
  constexpr double kLn2Lo = 1.90821492927058770002e-10;
  constexpr double kShift = 0x1.8p52;  // adding it rounds to an integer kept in the low bits
  const double xc = x < -708.0 ? -708.0 : x;
  const double shifted = xc * kLog2e + kShift;
  const double n = shifted - kShift;
  const double r = (xc - n * kLn2Hi) - n * kLn2Lo;
  double p = 1.0 / 6227020800.0;  // 1/13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  // n sits in the low mantissa bits of `shifted`; move n + 1023 into the exponent field
  // (unsigned arithmetic: wraps modulo 2^64 for negative n, no signed overflow).
  const std::uint64_t n_bits = std::bit_cast<std::uint64_t>(shifted) - std::bit_cast<std::uint64_t>(kShift);
  const double two_n = std::bit_cast<double>((n_bits + 1023u) << 52);
  const double result = p * two_n;
  return x == x ? result : x;
}

// tanh through exp_nonpositive: tanh|y| = (1 - t) / (1 + t), t = exp(-2|y|), which never
// overflows; absolute error ~1e-16.
inline double tanh_vectorisable(double y) {
  const double t = exp_nonpositive(-2.0 * std::fabs(y));
  return std::copysign((1.0 - t) / (1.0 + t), y);
}

// SplitMix64's finaliser: a bijective 64-bit mix whose output bits each depend on
// every input bit. The one copy outside plants/random.hpp: the policy runtime (which
// the controller links alone) may include nothing of ours.
inline std::uint64_t mix64(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

double CompiledPolicy::random_unit(std::size_t b, const double* inputs) const noexcept {
  std::uint64_t h = mix64(random_seed_ ^ mix64(b + 1));
  // + 0.0 turns -0.0 into +0.0, so equal values hash equally.
  for (std::size_t i = 0; i < hashed_inputs_; ++i) h = mix64(h ^ std::bit_cast<std::uint64_t>(inputs[i] + 0.0));
  return static_cast<double>(h >> 11) * 0x1.0p-52 - 1.0;  // 53 bits -> [-1, 1)
}

CompiledPolicy CompiledPolicy::compile(const Policy& policy, const PlantSpec& spec) {
  validate(policy, spec);
  CompiledPolicy out;
  out.input_count_ = spec.inputs.size();
  out.version_ = policy.version;
  out.complexity_ = ::fuzzyrl::policy::complexity(policy);
  const std::size_t inputs_per_step = spec.inputs.size() / static_cast<std::size_t>(std::max(spec.history, 1));

  // Rule bases in the plant's action order, so actions[a] is spec.actions[a].
  out.dim_begin_.push_back(0);
  if (policy.kind == PolicyKind::kUniformRandom) {
    out.uniform_random_ = true;
    out.random_seed_ = policy.random_seed;
    out.hashed_inputs_ = inputs_per_step;
    for (const ActionSpec& action : spec.actions) {
      out.bases_.push_back(Base{0.0, (action.high - action.low) / 2.0, (action.high + action.low) / 2.0, 0, 0});
    }
    for (std::size_t i = 0; i < inputs_per_step; ++i) out.used_inputs_.push_back(static_cast<int>(i));
    return out;
  }
  for (const ActionSpec& action : spec.actions) {
    const RuleBase& base = base_for(policy, action.name);
    Base flat{};
    flat.alpha = base.alpha;
    flat.scale = (action.high - action.low) / 2.0;
    flat.offset = (action.high + action.low) / 2.0;
    flat.rule_begin = static_cast<std::uint32_t>(out.rule_output_.size());
    for (const Rule& rule : base.rules) {
      out.rule_output_.push_back(rule.output);
      for (const Membership& dim : rule.dims) {
        const int index = spec.input_index(dim.input);
        out.dim_input_.push_back(static_cast<std::uint32_t>(index));
        out.dim_center_.push_back(dim.center);
        out.dim_inv_two_sigma2_.push_back(1.0 / (2.0 * dim.sigma * dim.sigma));
        out.used_inputs_.push_back(index);
        out.max_lag_ = std::max(out.max_lag_, static_cast<int>(static_cast<std::size_t>(index) / inputs_per_step));
      }
      out.dim_begin_.push_back(static_cast<std::uint32_t>(out.dim_input_.size()));
    }
    flat.rule_end = static_cast<std::uint32_t>(out.rule_output_.size());
    out.bases_.push_back(flat);
  }

  std::sort(out.used_inputs_.begin(), out.used_inputs_.end());
  out.used_inputs_.erase(std::unique(out.used_inputs_.begin(), out.used_inputs_.end()), out.used_inputs_.end());
  out.dim_column_.reserve(out.dim_input_.size());
  for (std::uint32_t input : out.dim_input_) {
    const auto it = std::lower_bound(out.used_inputs_.begin(), out.used_inputs_.end(), static_cast<int>(input));
    out.dim_column_.push_back(static_cast<std::uint32_t>(it - out.used_inputs_.begin()));
  }
  return out;
}

double CompiledPolicy::rule_exponent(std::size_t r, const double* inputs) const noexcept {
  double sum = 0.0;
  for (std::uint32_t d = dim_begin_[r]; d < dim_begin_[r + 1]; ++d) {
    const double t = inputs[dim_input_[d]] - dim_center_[d];
    sum += t * t * dim_inv_two_sigma2_[d];
  }
  return sum;
}

double CompiledPolicy::base_average(std::size_t b, const double* inputs) const noexcept {
  const Base& base = bases_[b];
  double num = 0.0;
  double den = 0.0;
  for (std::uint32_t r = base.rule_begin; r < base.rule_end; ++r) {
    const double m = std::exp(-rule_exponent(r, inputs));
    num += m * rule_output_[r];
    den += m;
  }
  if (den >= kMinActivationSum) return num / den;
  return shifted_average(b, inputs);
}

// sum m_i o_i / sum m_i is unchanged when every m_i is divided by the largest one, so
// compute w_i = exp(e_min - e_i): the most active rule weighs 1 and nothing underflows
// to 0/0. Also reached with NaN inputs, which then give NaN.
double CompiledPolicy::shifted_average(std::size_t b, const double* inputs) const noexcept {
  const Base& base = bases_[b];
  double e_min = std::numeric_limits<double>::infinity();
  for (std::uint32_t r = base.rule_begin; r < base.rule_end; ++r) e_min = std::min(e_min, rule_exponent(r, inputs));
  double num = 0.0;
  double den = 0.0;
  for (std::uint32_t r = base.rule_begin; r < base.rule_end; ++r) {
    const double e = rule_exponent(r, inputs);
    // e == e_min also covers every rule infinitely far away (inf - inf would be NaN).
    const double w = e == e_min ? 1.0 : std::exp(e_min - e);
    num += w * rule_output_[r];
    den += w;
  }
  return num / den;
}

void CompiledPolicy::weighted_average(std::span<const double> inputs, std::span<double> averages) const noexcept {
  if (uniform_random_) {
    for (std::size_t b = 0; b < bases_.size(); ++b) averages[b] = random_unit(b, inputs.data());
    return;
  }
  for (std::size_t b = 0; b < bases_.size(); ++b) averages[b] = base_average(b, inputs.data());
}

void CompiledPolicy::evaluate(std::span<const double> inputs, std::span<double> actions) const noexcept {
  if (uniform_random_) {
    for (std::size_t b = 0; b < bases_.size(); ++b) {
      actions[b] = bases_[b].offset + bases_[b].scale * random_unit(b, inputs.data());
    }
    return;
  }
  for (std::size_t b = 0; b < bases_.size(); ++b) {
    const Base& base = bases_[b];
    actions[b] = base.offset + base.scale * std::tanh(base.alpha * base_average(b, inputs.data()));
  }
}

std::size_t CompiledPolicy::batch_scratch_size(std::size_t n) const {
  // Per block: one column per used input, then exponent, numerator, denominator, and
  // one state's inputs for the underflow fallback.
  return n == 0 ? 0 : (used_inputs_.size() + 3) * std::min(n, kBlock) + input_count_;
}

void CompiledPolicy::evaluate_batch(const double* states, std::size_t n, std::size_t state_stride, double* actions,
                                    std::span<double> scratch) const {
  if (state_stride < input_count_) {
    throw std::invalid_argument("evaluate_batch: state_stride " + std::to_string(state_stride) +
                                " is below the plant's input count " + std::to_string(input_count_));
  }
  if (scratch.size() < batch_scratch_size(n)) {
    throw std::invalid_argument("evaluate_batch: scratch holds " + std::to_string(scratch.size()) +
                                " doubles, needs batch_scratch_size(" + std::to_string(n) +
                                ") = " + std::to_string(batch_scratch_size(n)));
  }
  if (uniform_random_) {
    for (std::size_t i = 0; i < n; ++i) {
      evaluate(std::span<const double>(states + i * state_stride, input_count_),
               std::span<double>(actions + i * bases_.size(), bases_.size()));
    }
    return;
  }
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t m = std::min(kBlock, n - start);
    evaluate_block(states + start * state_stride, m, state_stride, actions + start * bases_.size(), scratch.data());
  }
}

void CompiledPolicy::evaluate_batch(const double* states, std::size_t n, std::size_t state_stride,
                                    double* actions) const {
  std::vector<double> scratch(batch_scratch_size(n));
  evaluate_batch(states, n, state_stride, actions, scratch);
}

// Structure of arrays over the block: transpose the used inputs into columns, then the
// rule arithmetic on the columns.
void CompiledPolicy::evaluate_block(const double* states, std::size_t m, std::size_t state_stride, double* actions,
                                    double* scratch) const noexcept {
  const std::size_t columns = used_inputs_.size();
  double* cols = scratch;
  for (std::size_t u = 0; u < columns; ++u) {
    const auto input = static_cast<std::size_t>(used_inputs_[u]);
    double* col = cols + u * m;
    for (std::size_t i = 0; i < m; ++i) col[i] = states[i * state_stride + input];
  }
  const std::size_t action_count = bases_.size();
  evaluate_columns_block(
      m, [&](std::uint32_t d) -> const double* { return cols + dim_column_[d] * m; },
      [&](std::size_t i, double*) -> const double* { return states + i * state_stride; },
      [&](std::size_t b, std::size_t i, double v) { actions[i * action_count + b] = v; }, cols + columns * m);
}

// Per rule accumulate the exponent sum over all m states (contiguous, vectorisable) and
// take one exp per state and rule. Same operation order as the single-state path.
template <typename ColumnOf, typename RowOf, typename Put>
void CompiledPolicy::evaluate_columns_block(std::size_t m, ColumnOf column_of, RowOf row_of, Put put,
                                            double* scratch) const noexcept {
  double* expo = scratch;
  double* num = expo + m;
  double* den = num + m;
  double* row = den + m;  // input_count_ doubles for the fallback's state
  for (std::size_t b = 0; b < bases_.size(); ++b) {
    const Base& base = bases_[b];
    std::fill(num, num + m, 0.0);
    std::fill(den, den + m, 0.0);
    for (std::uint32_t r = base.rule_begin; r < base.rule_end; ++r) {
      std::fill(expo, expo + m, 0.0);
      for (std::uint32_t d = dim_begin_[r]; d < dim_begin_[r + 1]; ++d) {
        const double* col = column_of(d);
        const double c = dim_center_[d];
        const double k = dim_inv_two_sigma2_[d];
        for (std::size_t i = 0; i < m; ++i) {
          const double t = col[i] - c;
          expo[i] += t * t * k;
        }
      }
      const double o = rule_output_[r];
      for (std::size_t i = 0; i < m; ++i) {
        const double w = exp_nonpositive(-expo[i]);
        num[i] += w * o;
        den[i] += w;
      }
    }
    // Averages in place of the numerators; the rare underflowed (or NaN) state takes the
    // exact scalar fallback in a separate pass so that the main loops stay vectorised.
    for (std::size_t i = 0; i < m; ++i) num[i] = num[i] / den[i];
    for (std::size_t i = 0; i < m; ++i) {
      if (!(den[i] >= kMinActivationSum)) num[i] = shifted_average(b, row_of(i, row));
    }
    for (std::size_t i = 0; i < m; ++i) expo[i] = base.offset + base.scale * tanh_vectorisable(base.alpha * num[i]);
    for (std::size_t i = 0; i < m; ++i) put(b, i, expo[i]);
  }
}

std::size_t CompiledPolicy::column_scratch_size() const { return 3 * kBlock + input_count_; }

void CompiledPolicy::evaluate_columns(const double* const* columns, std::size_t n, double* const* actions,
                                      std::span<double> scratch) const {
  if (scratch.size() < column_scratch_size()) {
    throw std::invalid_argument("evaluate_columns: scratch holds " + std::to_string(scratch.size()) +
                                " doubles, needs column_scratch_size() = " + std::to_string(column_scratch_size()));
  }
  double* row = scratch.data() + 3 * kBlock;
  // A state's inputs by spec index (the ones the policy reads; the others stay 0).
  auto gather = [&](std::size_t i, double* buffer) -> const double* {
    std::fill(buffer, buffer + input_count_, 0.0);
    for (const int u : used_inputs_) buffer[u] = columns[u][i];
    return buffer;
  };
  if (uniform_random_) {
    for (std::size_t i = 0; i < n; ++i) {
      const double* inputs = gather(i, row);
      for (std::size_t b = 0; b < bases_.size(); ++b) {
        actions[b][i] = bases_[b].offset + bases_[b].scale * random_unit(b, inputs);
      }
    }
    return;
  }
  for (std::size_t start = 0; start < n; start += kBlock) {
    const std::size_t m = std::min(kBlock, n - start);
    evaluate_columns_block(
        m, [&](std::uint32_t d) -> const double* { return columns[dim_input_[d]] + start; },
        [&](std::size_t i, double* buffer) { return gather(start + i, buffer); },
        [&](std::size_t b, std::size_t i, double v) { actions[b][start + i] = v; }, scratch.data());
  }
}

}  // namespace fuzzyrl::policy

// ---------------------------------------------------------------------------
// Bytes (append_bytes / from_bytes)
// ---------------------------------------------------------------------------
// Layout, native byte order (every rank of one job runs the same binary): a magic
// word, the scalars, then each array as a 64-bit length and its elements.
namespace fuzzyrl::policy {
namespace {

constexpr std::uint32_t kBytesMagic = 0x46524350;  // "FRCP"

template <typename T>
void put(std::vector<unsigned char>& out, const T& value) {
  const auto* p = reinterpret_cast<const unsigned char*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}
template <typename T>
void put_array(std::vector<unsigned char>& out, const std::vector<T>& values) {
  put(out, static_cast<std::uint64_t>(values.size()));
  const auto* p = reinterpret_cast<const unsigned char*>(values.data());
  out.insert(out.end(), p, p + values.size() * sizeof(T));
}

struct Reader {
  const unsigned char* p;
  const unsigned char* end;
  template <typename T>
  T get(const char* what) {
    if (static_cast<std::size_t>(end - p) < sizeof(T)) {
      throw std::invalid_argument(std::string("compiled policy bytes: truncated at ") + what);
    }
    T value;
    std::memcpy(&value, p, sizeof(T));
    p += sizeof(T);
    return value;
  }
  template <typename T>
  std::vector<T> get_array(const char* what) {
    const auto n = get<std::uint64_t>(what);
    if (n > static_cast<std::uint64_t>(end - p) / sizeof(T)) {
      throw std::invalid_argument(std::string("compiled policy bytes: truncated in ") + what);
    }
    std::vector<T> values(static_cast<std::size_t>(n));
    if (!values.empty()) std::memcpy(values.data(), p, values.size() * sizeof(T));  // data() may be null when empty
    p += values.size() * sizeof(T);
    return values;
  }
};

}  // namespace

void CompiledPolicy::append_bytes(std::vector<unsigned char>& out) const {
  put(out, kBytesMagic);
  put(out, static_cast<std::uint64_t>(input_count_));
  put(out, version_);
  put(out, static_cast<std::int64_t>(complexity_));
  put(out, static_cast<std::int64_t>(max_lag_));
  put(out, static_cast<std::uint8_t>(uniform_random_ ? 1 : 0));
  put(out, random_seed_);
  put(out, static_cast<std::uint64_t>(hashed_inputs_));
  put(out, static_cast<std::uint64_t>(bases_.size()));
  for (const Base& b : bases_) {
    put(out, b.alpha);
    put(out, b.scale);
    put(out, b.offset);
    put(out, b.rule_begin);
    put(out, b.rule_end);
  }
  put_array(out, dim_begin_);
  put_array(out, rule_output_);
  put_array(out, dim_input_);
  put_array(out, dim_center_);
  put_array(out, dim_inv_two_sigma2_);
  put_array(out, used_inputs_);
  put_array(out, dim_column_);
}

CompiledPolicy CompiledPolicy::from_bytes(const unsigned char** cursor, const unsigned char* end) {
  Reader in{*cursor, end};
  if (in.get<std::uint32_t>("magic") != kBytesMagic) {
    throw std::invalid_argument("compiled policy bytes: not a compiled policy (magic word)");
  }
  CompiledPolicy out;
  out.input_count_ = static_cast<std::size_t>(in.get<std::uint64_t>("input_count"));
  out.version_ = in.get<std::uint64_t>("version");
  out.complexity_ = static_cast<int>(in.get<std::int64_t>("complexity"));
  out.max_lag_ = static_cast<int>(in.get<std::int64_t>("max_lag"));
  out.uniform_random_ = in.get<std::uint8_t>("uniform_random") != 0;
  out.random_seed_ = in.get<std::uint64_t>("random_seed");
  out.hashed_inputs_ = static_cast<std::size_t>(in.get<std::uint64_t>("hashed_inputs"));
  const auto n_bases = in.get<std::uint64_t>("bases");
  if (n_bases > 1024) throw std::invalid_argument("compiled policy bytes: implausible rule-base count");
  for (std::uint64_t i = 0; i < n_bases; ++i) {
    Base b{};
    b.alpha = in.get<double>("alpha");
    b.scale = in.get<double>("scale");
    b.offset = in.get<double>("offset");
    b.rule_begin = in.get<std::uint32_t>("rule_begin");
    b.rule_end = in.get<std::uint32_t>("rule_end");
    out.bases_.push_back(b);
  }
  out.dim_begin_ = in.get_array<std::uint32_t>("dim_begin");
  out.rule_output_ = in.get_array<double>("rule_output");
  out.dim_input_ = in.get_array<std::uint32_t>("dim_input");
  out.dim_center_ = in.get_array<double>("dim_center");
  out.dim_inv_two_sigma2_ = in.get_array<double>("dim_inv_two_sigma2");
  out.used_inputs_ = in.get_array<int>("used_inputs");
  out.dim_column_ = in.get_array<std::uint32_t>("dim_column");

  // Consistency, so that evaluating what was read never reads out of range.
  auto bad = [](const char* why) { throw std::invalid_argument(std::string("compiled policy bytes: ") + why); };
  const std::size_t rules = out.rule_output_.size();
  const std::size_t dims = out.dim_input_.size();
  if (out.dim_begin_.size() != rules + 1 || out.dim_begin_.front() != 0 || out.dim_begin_.back() != dims) {
    bad("rule dimension spans do not match the rules");
  }
  for (std::size_t r = 0; r < rules; ++r) {
    if (out.dim_begin_[r] > out.dim_begin_[r + 1]) bad("rule dimension spans are not ordered");
  }
  if (out.dim_center_.size() != dims || out.dim_inv_two_sigma2_.size() != dims || out.dim_column_.size() != dims) {
    bad("dimension arrays differ in length");
  }
  std::uint32_t next_rule = 0;
  for (const Base& b : out.bases_) {
    if (b.rule_begin != next_rule || b.rule_end < b.rule_begin || b.rule_end > rules) bad("rule-base spans do not chain");
    next_rule = b.rule_end;
  }
  if (next_rule != rules) bad("rules outside every rule base");
  for (std::uint32_t input : out.dim_input_) {
    if (input >= out.input_count_) bad("a dimension reads an input beyond the spec");
  }
  for (int input : out.used_inputs_) {
    if (input < 0 || static_cast<std::size_t>(input) >= out.input_count_) bad("a used input beyond the spec");
  }
  for (std::uint32_t column : out.dim_column_) {
    if (column >= out.used_inputs_.size()) bad("a dimension's column beyond the used inputs");
  }
  if (out.hashed_inputs_ > out.input_count_) bad("hashed inputs beyond the spec");
  *cursor = in.p;
  return out;
}

}  // namespace fuzzyrl::policy
