#pragma once
// What the fuzz targets count as a bug besides a sanitizer report: a reader that
// breaks its own promise (an exception type its header does not name, a file that
// does not read back what it wrote, a validated policy that computes NaN). bug()
// prints the reason and aborts, so libFuzzer saves the input as a crash artifact.
//
// Header-only; the fuzz targets run single-threaded.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <vector>

#include "rt_controller/policy/compiled_policy.hpp"
#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::fuzz {

[[noreturn]] inline void bug(const std::string& what) {
  std::fprintf(stderr, "fuzz: BUG: %s\n", what.c_str());
  std::abort();
}

// A validated policy compiles, and every action it computes is finite and inside the
// action's range, for every input vector whose entries are at most
// Limits::max_magnitude in size (validate.hpp: validation rejects what cannot be
// evaluated finitely). Tried at a few inputs: zeros, each rule's centres (that rule
// fully active), +-max_magnitude everywhere, alternating signs, and values spread
// over the range; through evaluate(), evaluate_batch() and evaluate_columns().
inline void check_evaluates_finitely(const policy::Policy& p, const policy::PlantSpec& spec) {
  policy::CompiledPolicy compiled;
  try {
    compiled = policy::CompiledPolicy::compile(p, spec);
  } catch (const std::exception& e) {
    bug(std::string("a validated policy does not compile: ") + e.what());
  }
  const std::size_t n_in = spec.inputs.size();
  const double big = policy::Limits{}.max_magnitude;
  std::vector<std::vector<double>> states;
  states.emplace_back(n_in, 0.0);
  states.emplace_back(n_in, big);
  states.emplace_back(n_in, -big);
  std::vector<double> alternating(n_in), spread(n_in);
  for (std::size_t i = 0; i < n_in; ++i) {
    alternating[i] = i % 2 == 0 ? big : -big;
    spread[i] = std::ldexp(i % 2 == 0 ? 1.0 : -1.0, static_cast<int>(i * 37 % 333) - 1)  // 2^-1 .. 2^331
                * (i % 3 == 0 ? 1.0 : 1e-3);
    if (std::abs(spread[i]) > big) spread[i] = std::copysign(big, spread[i]);
  }
  states.push_back(alternating);
  states.push_back(spread);
  std::size_t centred = 0;
  for (const auto& base : p.rule_bases) {
    for (const auto& rule : base.rules) {
      if (++centred > 16) break;  // enough: bounded time per input
      std::vector<double> s(n_in, 0.0);
      for (const auto& dim : rule.dims) s[static_cast<std::size_t>(spec.input_index(dim.input))] = dim.center;
      states.push_back(std::move(s));
    }
  }

  const std::size_t n_out = compiled.action_count();
  auto check = [&](const double* actions, std::size_t state, const char* path) {
    for (std::size_t a = 0; a < n_out; ++a) {
      const double v = actions[a];
      const auto& range = spec.actions[a];
      if (!std::isfinite(v) || v < range.low || v > range.high) {
        bug(std::string(path) + ": a validated policy computed " + policy::format_number(v) + " for action '" +
            range.name + "' at test input " + std::to_string(state) + " (range [" +
            policy::format_number(range.low) + ", " + policy::format_number(range.high) + "])");
      }
    }
  };
  std::vector<double> actions(n_out);
  std::vector<double> flat;
  for (std::size_t k = 0; k < states.size(); ++k) {
    compiled.evaluate(states[k], actions);
    check(actions.data(), k, "evaluate");
    flat.insert(flat.end(), states[k].begin(), states[k].end());
  }
  // The batch and column paths (the fitness engine's) on the same states.
  const std::size_t n = states.size();
  std::vector<double> batch(n * n_out);
  compiled.evaluate_batch(flat.data(), n, n_in, batch.data());
  for (std::size_t k = 0; k < n; ++k) check(batch.data() + k * n_out, k, "evaluate_batch");
  std::vector<std::vector<double>> columns(n_in, std::vector<double>(n));
  std::vector<const double*> column_ptrs(n_in);
  for (std::size_t i = 0; i < n_in; ++i) {
    for (std::size_t k = 0; k < n; ++k) columns[i][k] = states[k][i];
    column_ptrs[i] = columns[i].data();
  }
  std::vector<std::vector<double>> out_columns(n_out, std::vector<double>(n));
  std::vector<double*> out_ptrs(n_out);
  for (std::size_t a = 0; a < n_out; ++a) out_ptrs[a] = out_columns[a].data();
  std::vector<double> scratch(compiled.column_scratch_size());
  compiled.evaluate_columns(column_ptrs.data(), n, out_ptrs.data(), scratch);
  std::vector<double> row(n_out);
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t a = 0; a < n_out; ++a) row[a] = out_columns[a][k];
    check(row.data(), k, "evaluate_columns");
  }
}

}  // namespace fuzzyrl::fuzz
