// `fuzzyrl model equations` as a real process: the file it writes is a model every
// --model command reads, and a search on it is scored as on the real plant.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/trainer_model/cli_process.hpp"

namespace fuzzyrl::testing {
namespace {

class ModelEquationsCli : public CliProcessTest {
 protected:
  ModelEquationsCli() : CliProcessTest("fuzzyrl_model_equations_cli") {}
};

// evaluate on the equations model and on the real plant: the same start states give the
// same penalty; fpsrl searches on it; bad options are refused naming them.
TEST_F(ModelEquationsCli, ItsFileScoresAPolicyAsTheRealPlantDoes) {
  CliResult r = run("model equations --plant cartpole --out " + path("eq.json") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["substeps"], 10);
  const std::string policy = FUZZYRL_SWINGUP_POLICY;
  r = run("evaluate --plant cartpole --policy " + policy + " --model " + path("eq.json") + " --n-states 30 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto on_model = nlohmann::json::parse(r.out);
  r = run("evaluate --plant cartpole --policy " + policy + " --real --n-states 30 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto on_plant = nlohmann::json::parse(r.out);
  EXPECT_NEAR(on_model["penalty"].get<double>(), on_plant["penalty"].get<double>(),
              0.005 * on_plant["penalty"].get<double>());
  EXPECT_EQ(on_model["source"], "model");

  r = run("fpsrl --plant cartpole --model " + path("eq.json") + " --rules 2 --particles 10 --iterations 3 --n-states 10 "
          "--threads 1 --out " + path("p.json") + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto search = nlohmann::json::parse(r.out);
  EXPECT_EQ(search["evaluations"], 30);
  EXPECT_LT(search["model_fitness"].get<double>(), 0.0);

  r = run("model equations --plant cartpole --substeps 0 --out " + path("bad.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--substeps"), std::string::npos) << r.err;
  r = run("model equations --plant ib --out " + path("bad.json"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--plant"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace fuzzyrl::testing
