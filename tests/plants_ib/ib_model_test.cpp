// IbModel against the spec's closed-form facts: constants, the goldstone penalty
// table, the deterministic state after construction, the steering rules.
#include <gtest/gtest.h>

#include <cmath>

#include "plants/ib/ib.hpp"
#include "plants/ib/ib_golden.hpp"
#include "ib_test_util.hpp"

namespace fuzzyrl::plants {
namespace {

TEST(PlantsIbModel, ShiftStepIsTheSpecFormula) {
  const double s_req = std::sin((15.0 / 180.0) * 3.141592653589793);
  EXPECT_EQ(kIbShiftStep, ((s_req / 0.9) * 100.0) / 5.0);
}

// rho_min from the formula with glibc's cbrt agrees with the reference's table to
// about an ulp (IB_SPEC.md §7; the model uses the table).
TEST(PlantsIbModel, ComputedRhoMinAgreesWithTable) {
  const double table[13] = {-1.204892996301348,  -1.1993318723919444, -1.1826274907236072, -1.1547005383792515,
                            -1.1153550716504106, -1.064138980767423,  1.0,                 1.064138980767423,
                            1.1153550716504106,  1.1547005383792515,  1.1826274907236072,  1.1993318723919442,
                            1.204892996301348};
  for (int i = -6; i <= 6; ++i) {
    EXPECT_NEAR(IbModel::computed_rho_min(i), table[i + 6], 1e-15) << "i = " << i;
  }
}

TEST(PlantsIbModel, PenaltyAtOptimumMatchesSpecTable) {
  const IbModel model;
  const double rho_opt[13] = {-1.0, -0.9659258262890684, -0.8660254037844386, -0.7071067811865477,
                              -0.5000000000000004, -0.25881904510252074, 0.25881904510252074, 0.25881904510252074,
                              0.49999999999999994, 0.7071067811865475, 0.8660254037844386, 0.9659258262890683, 1.0};
  const double p_opt[13] = {-1.0, -0.9739173274539701, -0.8981520979821778, -0.7798755098705804,
                            -0.6301493178701001, -0.46270496280167156, -0.29245331620146764, -0.4627049628016716,
                            -0.6301493178700998, -0.7798755098705803, -0.8981520979821778, -0.9739173274539698,
                            -1.0};
  for (int i = -6; i <= 6; ++i) {
    EXPECT_NEAR(model.penalty(i, rho_opt[i + 6]), p_opt[i + 6], 1e-15) << "i = " << i;
    // It is the minimum along this angle.
    EXPECT_LT(model.penalty(i, rho_opt[i + 6]), model.penalty(i, rho_opt[i + 6] + 0.05));
    EXPECT_LT(model.penalty(i, rho_opt[i + 6]), model.penalty(i, rho_opt[i + 6] - 0.05));
  }
}

// IB_SPEC.md §5: the deterministic part of the state after construction.
TEST(PlantsIbModel, ConstructionStateMatchesSpecTable) {
  struct Row {
    double p0, he, ve, ge, coc, oc;
    int d, r, phi;
    double mc;
  };
  const Row rows[] = {
      {10, 0.7999999999999998, 0.32269503546099293, 0.09016393442622953, 31.500392308747937, 31.50007730482485, 1, 1,
       1, 0.4452898298639402},
      {50, 0.0, 0.2524752475247525, 0.2524752475247525, 70.10541234668786, 70.10471129256439, 1, 1, 0, -0.0},
      {100, -1.0, 0.00980392156862745, 0.3344370860927152, 190.56626845863, 190.56436279594539, -1, 1, -1,
       0.40246780767987467},
  };
  const IbModel model;
  for (const auto& row : rows) {
    IbNumpyRandom rng(17);
    IbState s;
    model.reset(s, row.p0, rng);
    EXPECT_EQ(s.he, row.he);
    EXPECT_EQ(s.ve, row.ve);
    EXPECT_EQ(s.ge, row.ge);
    EXPECT_EQ(s.coc, row.coc);
    for (double o : s.o) EXPECT_EQ(o, row.coc);
    EXPECT_EQ(s.oc, row.oc);
    EXPECT_EQ(s.gs_domain, row.d);
    EXPECT_EQ(s.gs_sys_response, row.r);
    EXPECT_EQ(s.gs_phi_idx, row.phi);
    EXPECT_EQ(s.mc, row.mc);
    EXPECT_EQ(s.fb, 60.71428571428571);
    EXPECT_FALSE(s.init);
    EXPECT_EQ(s.cost, 3.0 * s.f + s.c);
    EXPECT_EQ(s.reward, -s.cost);
  }
}

TEST(PlantsIbModel, ResetRejectsSetpointOutsideRange) {
  const IbModel model;
  IbFastRandom rng(1);
  IbState s;
  EXPECT_THROW(model.reset(s, 100.5, rng), std::invalid_argument);
  EXPECT_THROW(model.reset(s, std::nan(""), rng), std::invalid_argument);
}

// The exposed steering rules are exactly what the benchmark does: they predict the
// golden v, g, h, he columns bit for bit, edge inputs (clipping) included.
TEST(PlantsIbModel, SteeringRulesPredictGoldenColumnsExactly) {
  const auto file = read_ib_golden(test::golden_path("ib_p100_edge.csv"));
  for (std::size_t t = 1; t < file.rows.size(); ++t) {
    const auto& prev = file.rows[t - 1].state;  // p, v, g, h, he, ...
    const auto& now = file.rows[t].state;
    const auto& a = file.rows[t].action;
    ASSERT_EQ(ib_next_velocity(prev[1], a[0]), now[1]) << "step " << t;
    ASSERT_EQ(ib_next_gain(prev[2], a[1]), now[2]) << "step " << t;
    ASSERT_EQ(ib_next_shift(prev[3], a[2]), now[3]) << "step " << t;
    ASSERT_EQ(ib_effective_shift(now[3], now[0]), now[4]) << "step " << t;
  }
}

TEST(PlantsIbModel, StateVectorRoundTripsAndNamesBadEntries) {
  const IbModel model;
  IbFastRandom rng(5);
  IbState s;
  model.reset(s, 70, rng);
  for (int i = 0; i < 50; ++i) model.step(s, 0.3, -0.7, 1.0, rng);
  std::vector<double> vec(kIbStateSize);
  ib_state_to_vector(s, vec);
  const IbState back = ib_state_from_vector(vec);
  std::vector<double> again(kIbStateSize);
  ib_state_to_vector(back, again);
  EXPECT_EQ(vec, again);

  auto bad = vec;
  bad[25] = 7;  // gs_phi_idx
  try {
    ib_state_from_vector(bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gs_phi_idx"), std::string::npos) << e.what();
  }
  bad = vec;
  bad[2] = std::nan("");
  EXPECT_THROW(ib_state_from_vector(bad), std::invalid_argument);
  bad = vec;
  bad[23] = 0;  // gs_domain must be +-1
  EXPECT_THROW(ib_state_from_vector(bad), std::invalid_argument);
  bad = vec;
  bad[31] = 2.5;  // sp_step must be an integer
  EXPECT_THROW(ib_state_from_vector(bad), std::invalid_argument);
  EXPECT_THROW(ib_state_from_vector(std::vector<double>(3)), std::invalid_argument);
}

}  // namespace
}  // namespace fuzzyrl::plants
