#pragma once
// AMIFS feature selection (Tesmer and Estevez, 2004), the second step of the
// paper's feature selection (section 2.3.2): greedy forward selection of the
// features most informative about one target (here: one action dimension of the
// PSO-P labels), penalising redundancy with the features already chosen.
//
// Estimator: every variable is discretised into B equal-frequency bins (B = 10 by
// default; the thresholds are the sample quantiles at b/B, b = 1..B-1, and a value
// goes to the number of distinct thresholds <= it, so tied values always share a
// bin and a constant variable has one bin and entropy 0). Entropies and mutual
// information are the plug-in (maximum-likelihood) values of the resulting
// histograms, in nats:
//   H(X)   = - sum_x p(x) ln p(x)
//   I(X;Y) = sum_{x,y} p(x,y) ln( p(x,y) / (p(x) p(y)) )
// With n samples the plug-in I is biased upwards by about (B-1)^2 / (2n) nats
// (0.02 for B = 10, n = 2000), the same for every pair of continuous variables, so
// it does not change the ranking much.
//
// Criterion: with S the features selected so far and A the target, the next
// feature is
//   argmax_{f_i not in S}  G(f_i) = I(A; f_i) - (1/|S|) sum_{f_s in S} I(f_i; f_s) / Hn(f_s),
//   Hn(f_s) = min(H(f_s), H(A)),
// i.e. Battiti's MIFS with the redundancy weight beta replaced by the adaptive
// normalisation 1 / (|S| Hn(f_s)) of AMIFS (the first feature is the most relevant
// one, S empty). I(f_i; f_s) <= H(f_s), so each normalised redundancy term is at
// most 1 when H(f_s) <= H(A); a term with Hn(f_s) = 0 is 0 (a constant f_s carries
// no information, so it cannot be redundant with anything). Ties go to the lower
// feature index, so the result is deterministic.
//
// Thread contract: pure functions of their arguments; any thread. They allocate.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace fuzzyrl::trainer {

struct AmifsOptions {
  std::size_t bins = 10;    // B, equal-frequency bins per variable
  std::size_t select = 4;   // how many features to select (capped at the number of features)
};

// One selection step: the chosen feature, its relevance I(A; f), its normalised
// redundancy term (1/|S|) sum I(f; f_s) / Hn(f_s), and the score G = relevance - redundancy.
struct AmifsStep {
  std::size_t feature = 0;
  double relevance = 0.0;
  double redundancy = 0.0;
  double score = 0.0;
};

// A variable discretised by the scheme above: bin index per sample, bins used.
struct Discretised {
  std::vector<std::uint16_t> bin;
  std::size_t bins = 0;
};
Discretised discretise_equal_frequency(std::span<const double> values, std::size_t bins);

double entropy(const Discretised& x);
double mutual_information(const Discretised& x, const Discretised& y);

// The features, discretised once so several targets can share them.
struct DiscretisedFeatures {
  std::vector<Discretised> features;
  std::size_t samples = 0;
};
// `features` is row-major samples x count. Throws std::invalid_argument if the sizes
// disagree, there are fewer than 2 samples, bins < 2, or a value is not finite
// (naming the sample and feature).
DiscretisedFeatures discretise_features(std::span<const double> features, std::size_t samples, std::size_t count,
                                        std::size_t bins);

// AMIFS for one target (one value per sample). Returns options.select steps in
// selection order.
std::vector<AmifsStep> amifs_select(const DiscretisedFeatures& features, std::span<const double> target,
                                    const AmifsOptions& options = {});

}  // namespace fuzzyrl::trainer
