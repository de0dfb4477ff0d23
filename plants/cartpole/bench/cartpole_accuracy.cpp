// Accuracy of the Bullet cart-pole against the analytic model (fine RK4, 400
// substeps per control step) over many random-force trajectories of 2 s, for
// several substep counts: the figures behind the bound in the dynamics test.
// Prints one JSON object. Not run by ctest.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "plants/cartpole/cartpole_plant.hpp"
#include "tests/plants_cartpole/analytic_cartpole.hpp"

int main() {
  using namespace fuzzyrl::plants;
  constexpr int kTrajectories = 50, kSteps = 100;
  std::printf("{\"trajectories\": %d, \"seconds_each\": %.1f, \"worst_angle_error_rad\": {", kTrajectories,
              kSteps * 0.02);
  bool first = true;
  for (int substeps : {10, 20, 40}) {
    CartPoleParams params;
    params.substeps = substeps;
    const CartPolePlant plant(params);
    auto state = plant.make_state();
    std::mt19937_64 rng(7);  // the same trajectories for every substep count
    std::uniform_real_distribution<double> force(-30.0, 30.0), start(-3.1, 3.1);
    double worst = 0;
    for (int t = 0; t < kTrajectories; ++t) {
      testing::State4 reference{start(rng), 0, 0, 0};
      plant.set_full_state(*state, reference, 0);
      for (int i = 0; i < kSteps; ++i) {
        const double f = force(rng);
        double obs[4];
        plant.step(*state, std::span<const double>(&f, 1), obs);
        reference = testing::analytic_step(params, reference, f, 400);
        worst = std::max(worst, std::abs(wrap_angle(obs[0] - reference[0])));
      }
    }
    std::printf("%s\"%d\": %.3g", first ? "" : ", ", substeps, worst);
    first = false;
  }
  std::printf("}}\n");
  return 0;
}
