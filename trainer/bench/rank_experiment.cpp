// Model quality where it matters: do F~ (model) and F (real plant) rank policies
// alike? Evaluates random policies and partly optimised ones (a seeded hill climb
// on F~ from random starts) on the model and on the real plant (test start
// states for both), and prints one JSON object with every pair and Spearman's rank
// correlation. Progress on stderr.
//
//   trainer_rank_experiment --plant cartpole --model cp.json [--random 20]
//       [--climbs 12] [--iterations 15] [--seed 1] [--data ib.csv]
//       [--reward exact|goal_gated|goal_network]   (cart-pole: override the file's reward)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "rt_controller/policy/random_policy.hpp"
#include "trainer/fitness/fitness.hpp"

namespace fuzzyrl::trainer {
namespace {

struct Args {
  std::string plant = "cartpole";
  std::string model;
  std::string data;
  std::string reward;  // empty: as recorded in the model file
  int random = 20;
  int climbs = 12;
  int iterations = 15;
  int candidates = 6;
  std::uint64_t seed = 1;
};

Args parse(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const std::string v = argv[i + 1];
    if (k == "--plant") a.plant = v;
    else if (k == "--model") a.model = v;
    else if (k == "--data") a.data = v;
    else if (k == "--reward") a.reward = v;
    else if (k == "--random") a.random = std::stoi(v);
    else if (k == "--climbs") a.climbs = std::stoi(v);
    else if (k == "--iterations") a.iterations = std::stoi(v);
    else if (k == "--candidates") a.candidates = std::stoi(v);
    else if (k == "--seed") a.seed = std::stoull(v);
    else throw std::invalid_argument("unknown option " + k);
  }
  if (a.model.empty()) throw std::invalid_argument("--model MODEL.json is required");
  return a;
}

policy::RandomPolicyOptions options_for(const std::string& plant) {
  policy::RandomPolicyOptions o;
  if (plant == "ib") {
    o.inputs = {"f@0", "v@7", "c@13", "h@0", "c@0", "f@1", "c@15", "p@0", "h@4", "h@10"};
    o.inputs_per_rule = 2;
    o.center_low = 0;
    o.center_high = 100;
    o.sigma_low = 5;
    o.sigma_high = 60;
  } else {
    o.rules_per_base = 4;
    o.center_low = -3;
    o.center_high = 3;
    o.sigma_low = 0.3;
    o.sigma_high = 4;
  }
  return o;
}

// A Gaussian step on every parameter of the policy (sigmas kept positive).
policy::Policy mutate(const policy::Policy& p, double scale, std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  policy::Policy q = p;
  for (policy::RuleBase& b : q.rule_bases) {
    b.alpha = std::clamp(b.alpha + 0.3 * scale * n(rng), 0.05, 10.0);
    for (policy::Rule& r : b.rules) {
      r.output = std::clamp(r.output + 0.3 * scale * n(rng), -1.0, 1.0);
      for (policy::Membership& m : r.dims) {
        const double width = std::max(1.0, std::abs(m.center));
        m.center += 0.3 * scale * width * n(rng);
        m.sigma = std::max(1e-3, m.sigma * std::exp(0.3 * scale * n(rng)));
      }
    }
  }
  return q;
}

std::vector<double> evaluate_all(FitnessEngine& engine, const std::vector<policy::Policy>& pols) {
  std::vector<policy::CompiledPolicy> compiled;
  for (const auto& p : pols) compiled.push_back(policy::CompiledPolicy::compile(p, engine.spec()));
  std::vector<const policy::CompiledPolicy*> ptrs;
  for (const auto& c : compiled) ptrs.push_back(&c);
  std::vector<FitnessResult> out(pols.size());
  engine.evaluate(ptrs, out);
  std::vector<double> f;
  for (const auto& r : out) f.push_back(r.fitness);
  return f;
}

std::vector<double> ranks(const std::vector<double>& x) {
  std::vector<std::size_t> idx(x.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
  std::vector<double> r(x.size());
  for (std::size_t i = 0; i < idx.size();) {
    std::size_t j = i;
    while (j + 1 < idx.size() && x[idx[j + 1]] == x[idx[i]]) ++j;
    for (std::size_t k = i; k <= j; ++k) r[idx[k]] = 0.5 * static_cast<double>(i + j) + 1.0;
    i = j + 1;
  }
  return r;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n;
  const double mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

int run(int argc, char** argv) {
  const Args a = parse(argc, argv);
  const auto t0 = std::chrono::steady_clock::now();
  const policy::PlantSpec& spec = *policy::find_plant_spec(a.plant);
  FitnessSetup setup;
  setup.plant = a.plant;
  setup.data_path = a.data;
  setup.seed = a.seed;
  setup.model_path = a.model;
  std::shared_ptr<const WorldModel> model = load_world_model(a.model, a.plant);
  if (!a.reward.empty()) model = with_cartpole_reward(*model, cartpole_reward_from_name(a.reward));
  const std::string reward_used = model->options_json().is_object() && model->options_json().contains("reward")
                                      ? model->options_json()["reward"].get<std::string>()
                                      : std::string();
  setup.states = StateSet::kTrain;
  auto model_train = make_model_fitness_engine(setup, model);  // the search sees the training states
  setup.states = StateSet::kTest;
  auto model_test = make_model_fitness_engine(setup, model);
  setup.real = true;
  auto real_test = make_fitness_engine(setup);

  const policy::RandomPolicyOptions opt = options_for(a.plant);
  std::vector<policy::Policy> pols;
  std::vector<std::string> kinds;
  for (int i = 0; i < a.random; ++i) {
    pols.push_back(policy::random_policy(spec, a.seed * 1000 + static_cast<std::uint64_t>(i), opt));
    kinds.emplace_back("random");
  }
  // Hill climbs on F~ (train states): (1 + lambda) with a shrinking step.
  std::mt19937_64 rng(a.seed * 7919 + 1);
  for (int c = 0; c < a.climbs; ++c) {
    policy::Policy best = policy::random_policy(spec, a.seed * 5000 + static_cast<std::uint64_t>(c), opt);
    double best_f = evaluate_all(*model_train, {best})[0];
    for (int it = 0; it < a.iterations; ++it) {
      const double scale = 1.0 - 0.8 * it / std::max(1, a.iterations);
      std::vector<policy::Policy> cand;
      for (int k = 0; k < a.candidates; ++k) cand.push_back(mutate(best, scale, rng));
      const std::vector<double> f = evaluate_all(*model_train, cand);
      const auto m = std::max_element(f.begin(), f.end());
      if (*m > best_f) {
        best_f = *m;
        best = cand[static_cast<std::size_t>(m - f.begin())];
      }
    }
    std::fprintf(stderr, "rank experiment: climb %d/%d: F~(train) = %.2f\n", c + 1, a.climbs, best_f);
    pols.push_back(best);
    kinds.emplace_back("optimised");
  }
  std::fprintf(stderr, "rank experiment: evaluating %zu policies on the model and the real plant (test states)\n", pols.size());
  const std::vector<double> fm = evaluate_all(*model_test, pols);
  const std::vector<double> fr = evaluate_all(*real_test, pols);
  const double rho = pearson(ranks(fm), ranks(fr));
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < pols.size(); ++i) list.push_back({{"kind", kinds[i]}, {"model_fitness", fm[i]}, {"real_fitness", fr[i]}});
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const nlohmann::json out{{"plant", a.plant}, {"model", a.model}, {"reward", reward_used}, {"policies", pols.size()}, {"spearman", rho},
                           {"pearson", pearson(fm, fr)}, {"seconds", seconds}, {"evaluations", list}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}

}  // namespace
}  // namespace fuzzyrl::trainer

int main(int argc, char** argv) {
  try {
    return fuzzyrl::trainer::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trainer_rank_experiment: error: %s\n", e.what());
    return 2;
  }
}
