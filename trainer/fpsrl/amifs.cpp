// AMIFS: equal-frequency histograms, plug-in mutual information, greedy selection
// (the estimator and the formula are written out in amifs.hpp).
#include "trainer/fpsrl/amifs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fuzzyrl::trainer {

Discretised discretise_equal_frequency(std::span<const double> values, std::size_t bins) {
  if (bins < 2 || bins > std::numeric_limits<std::uint16_t>::max()) {
    throw std::invalid_argument("amifs: bins must be in [2, 65535], got " + std::to_string(bins));
  }
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  const std::size_t n = sorted.size();
  // Quantile thresholds; duplicates removed so tied values share one bin.
  std::vector<double> thresholds;
  for (std::size_t b = 1; b < bins && n > 0; ++b) {
    const double t = sorted[std::min(n - 1, b * n / bins)];
    if (t > sorted.front() && (thresholds.empty() || t > thresholds.back())) thresholds.push_back(t);
  }
  Discretised d;
  d.bins = thresholds.size() + 1;
  d.bin.assign(n, 0);  // (assign, not resize: GCC 12 warns falsely with -Wnull-dereference on the latter)
  for (std::size_t i = 0; i < n; ++i) {
    d.bin[i] = static_cast<std::uint16_t>(std::upper_bound(thresholds.begin(), thresholds.end(), values[i]) -
                                          thresholds.begin());
  }
  return d;
}

double entropy(const Discretised& x) {
  std::vector<std::size_t> count(x.bins, 0);
  for (const auto b : x.bin) ++count[b];
  const double n = static_cast<double>(x.bin.size());
  double h = 0.0;
  for (const std::size_t c : count) {
    if (c == 0) continue;
    const double p = static_cast<double>(c) / n;
    h -= p * std::log(p);
  }
  return h;
}

double mutual_information(const Discretised& x, const Discretised& y) {
  if (x.bin.size() != y.bin.size()) throw std::invalid_argument("amifs: variables of different sample counts");
  std::vector<std::size_t> joint(x.bins * y.bins, 0), px(x.bins, 0), py(y.bins, 0);
  for (std::size_t i = 0; i < x.bin.size(); ++i) {
    ++joint[x.bin[i] * y.bins + y.bin[i]];
    ++px[x.bin[i]];
    ++py[y.bin[i]];
  }
  const double n = static_cast<double>(x.bin.size());
  double mi = 0.0;
  for (std::size_t a = 0; a < x.bins; ++a) {
    for (std::size_t b = 0; b < y.bins; ++b) {
      const std::size_t c = joint[a * y.bins + b];
      if (c == 0) continue;
      // p(x,y) / (p(x) p(y)) = c n / (cx cy)
      mi += static_cast<double>(c) / n *
            std::log(static_cast<double>(c) * n / (static_cast<double>(px[a]) * static_cast<double>(py[b])));
    }
  }
  return std::max(0.0, mi);  // rounding can leave -1e-17 for independent variables
}

DiscretisedFeatures discretise_features(std::span<const double> features, std::size_t samples, std::size_t count,
                                        std::size_t bins) {
  if (samples < 2) throw std::invalid_argument("amifs: need at least 2 samples, got " + std::to_string(samples));
  if (features.size() != samples * count) {
    throw std::invalid_argument("amifs: feature matrix has " + std::to_string(features.size()) + " values, expected " +
                                std::to_string(samples) + " x " + std::to_string(count));
  }
  DiscretisedFeatures out;
  out.samples = samples;
  std::vector<double> column(samples);
  for (std::size_t f = 0; f < count; ++f) {
    for (std::size_t i = 0; i < samples; ++i) {
      column[i] = features[i * count + f];
      if (!std::isfinite(column[i])) {
        throw std::invalid_argument("amifs: feature " + std::to_string(f) + " of sample " + std::to_string(i) +
                                    " is not finite");
      }
    }
    out.features.push_back(discretise_equal_frequency(column, bins));
  }
  return out;
}

std::vector<AmifsStep> amifs_select(const DiscretisedFeatures& features, std::span<const double> target,
                                    const AmifsOptions& options) {
  if (target.size() != features.samples) {
    throw std::invalid_argument("amifs: target has " + std::to_string(target.size()) + " samples, features " +
                                std::to_string(features.samples));
  }
  for (std::size_t i = 0; i < target.size(); ++i) {
    if (!std::isfinite(target[i])) throw std::invalid_argument("amifs: target of sample " + std::to_string(i) + " is not finite");
  }
  const Discretised a = discretise_equal_frequency(target, options.bins);
  const double h_a = entropy(a);
  const std::size_t m = features.features.size();

  std::vector<double> relevance(m), redundancy_sum(m, 0.0);
  for (std::size_t f = 0; f < m; ++f) relevance[f] = mutual_information(a, features.features[f]);
  std::vector<bool> chosen(m, false);
  std::vector<AmifsStep> steps;
  const std::size_t want = std::min(options.select, m);
  while (steps.size() < want) {
    const double count = static_cast<double>(steps.size());
    std::size_t best = m;
    double best_score = -std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < m; ++f) {
      if (chosen[f]) continue;
      const double red = steps.empty() ? 0.0 : redundancy_sum[f] / count;
      const double score = relevance[f] - red;
      if (score > best_score) {
        best_score = score;
        best = f;
      }
    }
    chosen[best] = true;
    steps.push_back({best, relevance[best], steps.empty() ? 0.0 : redundancy_sum[best] / count, best_score});
    // Add the new feature's normalised redundancy to every remaining candidate.
    const Discretised& s = features.features[best];
    const double hn = std::min(entropy(s), h_a);
    if (hn <= 0.0) continue;
    for (std::size_t f = 0; f < m; ++f) {
      if (!chosen[f]) redundancy_sum[f] += mutual_information(features.features[f], s) / hn;
    }
  }
  return steps;
}

}  // namespace fuzzyrl::trainer
