#pragma once
// CompiledPolicy: the flat, immutable evaluation form of a validated Policy.
//
// Thread contract: a CompiledPolicy is immutable after compile(); any number of
// threads may evaluate it at once. evaluate() is real-time safe (no allocation, no
// locks, no exceptions). compile() allocates and throws; call it off the RT thread.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "rt_controller/policy/policy.hpp"

namespace fuzzyrl::policy {

class CompiledPolicy {
 public:
  // Validates (see validate.hpp) and compiles. Throws ValidationError naming the
  // offending field path and the reason.
  static CompiledPolicy compile(const Policy& policy, const PlantSpec& spec);

  // One state. `inputs` holds every input of the plant spec, by spec index (for the
  // IB the 180 lagged values); `actions` receives one value per action, scaled to
  // the action's range. Real-time safe. Preconditions (sizes) are checked by the
  // caller once; in release builds they are not re-checked here.
  void evaluate(std::span<const double> inputs, std::span<double> actions) const noexcept;

  // The same, before tanh and scaling: the weighted average of rule outputs per
  // rule base (what fuzzylite computes), for conformance tests. Real-time safe.
  // (A kUniformRandom policy gives its draws in [-1, 1) here.)
  // When every activation of a rule base underflows (far from all centres) the
  // average is computed relative to the most active rule instead of 0/0; NaN inputs
  // give NaN.
  void weighted_average(std::span<const double> inputs, std::span<double> averages) const noexcept;

  // N states at once. `states` is row-major N x input_count() (row stride
  // `state_stride` >= input_count()), `actions` row-major N x action_count().
  // Agrees with evaluate() to 1e-12. No allocation when `scratch` is large enough
  // (batch_scratch_size(n) doubles); throws std::invalid_argument otherwise.
  // Blocks of 64 states are transposed into columns so that each rule's exponent sum
  // and its exp (an inline polynomial, a few ulp from std::exp) vectorise.
  // Thread-safe (const); real-time safe with a caller-owned scratch of the right size.
  std::size_t batch_scratch_size(std::size_t n) const;
  void evaluate_batch(const double* states, std::size_t n, std::size_t state_stride,
                      double* actions, std::span<double> scratch) const;
  // Convenience: allocates its scratch.
  void evaluate_batch(const double* states, std::size_t n, std::size_t state_stride,
                      double* actions) const;

  // N states held column-wise (structure of arrays): input k of state i at
  // columns[k][i] (columns has input_count() pointers; those of inputs the policy does
  // not read may be null), action b of state i written to actions[b][i]. The same
  // values as evaluate_batch() bit for bit, and each state's actions depend on that
  // state alone. No allocation when `scratch` holds column_scratch_size() doubles
  // (throws std::invalid_argument otherwise). Thread-safe (const).
  std::size_t column_scratch_size() const;
  void evaluate_columns(const double* const* columns, std::size_t n, double* const* actions,
                        std::span<double> scratch) const;

  // The compiled form as bytes and back, exactly (every double bit for bit), for
  // sending a policy to another process (the MPI scale-out, trainer/distributed): the
  // receiver evaluates the same numbers without recompiling. append_bytes() adds the
  // bytes to `out`; from_bytes() reads one policy from [*cursor, end), moves *cursor
  // past it, and throws std::invalid_argument for truncated or inconsistent bytes
  // (indices out of range, rule spans that do not chain).
  void append_bytes(std::vector<unsigned char>& out) const;
  static CompiledPolicy from_bytes(const unsigned char** cursor, const unsigned char* end);

  std::size_t input_count() const { return input_count_; }
  std::size_t action_count() const { return bases_.size(); }
  std::uint64_t version() const { return version_; }
  int complexity() const { return complexity_; }
  bool uniform_random() const { return uniform_random_; }
  // Largest lag any input reads (0 for cart-pole), so a history window knows its depth.
  int max_lag() const { return max_lag_; }
  // Spec indices of the inputs the policy reads, sorted and unique.
  const std::vector<int>& used_inputs() const { return used_inputs_; }

 private:
  // A rule base: rules [rule_begin, rule_end) of the rule arrays.
  struct Base {
    double alpha;
    double scale;   // (high - low) / 2
    double offset;  // (high + low) / 2
    std::uint32_t rule_begin;
    std::uint32_t rule_end;
  };
  // Rule r uses dimensions [dim_begin[r], dim_begin[r + 1]) of the dimension arrays.
  std::vector<Base> bases_;
  std::vector<std::uint32_t> dim_begin_;
  std::vector<double> rule_output_;
  std::vector<std::uint32_t> dim_input_;    // spec index
  std::vector<double> dim_center_;
  std::vector<double> dim_inv_two_sigma2_;  // 1 / (2 sigma^2)
  std::vector<int> used_inputs_;
  // Batch path: dimension d reads column dim_column_[d] of the block transposed into
  // scratch (one column per used input), so the inner loops run over contiguous states.
  std::vector<std::uint32_t> dim_column_;
  // PolicyKind::kUniformRandom: bases_ carry only scale and offset (no rules); the
  // actions hash random_seed_ with the first hashed_inputs_ inputs (the newest step).
  bool uniform_random_ = false;
  std::uint64_t random_seed_ = 0;
  std::size_t hashed_inputs_ = 0;
  std::size_t input_count_ = 0;
  std::uint64_t version_ = 0;
  int complexity_ = 0;
  int max_lag_ = 0;

  // States per block of the batch path: small enough for the block to stay in L1.
  static constexpr std::size_t kBlock = 64;
  // kUniformRandom: the draw in [-1, 1) for action b at this state.
  double random_unit(std::size_t b, const double* inputs) const noexcept;
  // Rule-base b's weighted average for one state (with the underflow fallback).
  double base_average(std::size_t b, const double* inputs) const noexcept;
  // The same computed relative to the most active rule, when every activation underflows.
  double shifted_average(std::size_t b, const double* inputs) const noexcept;
  // Exponent sum of rule r: sum over its dimensions of (x - c)^2 / (2 sigma^2).
  double rule_exponent(std::size_t r, const double* inputs) const noexcept;
  // One block of at most kBlock states of the batch path.
  void evaluate_block(const double* states, std::size_t m, std::size_t state_stride, double* actions,
                      double* scratch) const noexcept;
  // The rule arithmetic of one block on inputs already in columns: column_of(d) gives
  // dimension d's m values, row_of(i, buffer) state i's inputs by spec index (for the
  // underflow fallback), put(b, i, value) stores an action.
  template <typename ColumnOf, typename RowOf, typename Put>
  void evaluate_columns_block(std::size_t m, ColumnOf column_of, RowOf row_of, Put put, double* scratch) const noexcept;
};

}  // namespace fuzzyrl::policy
