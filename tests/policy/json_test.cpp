// Policy files: bit-exact round trip, and a clear error for each kind of bad file.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "tests/policy/test_names.hpp"

#include "rt_controller/policy/policy_json.hpp"
#include "rt_controller/policy/random_policy.hpp"
#include "rt_controller/policy/validate.hpp"

namespace fuzzyrl::policy {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("fuzzyrl_policy_test_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

bool bit_equal(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_same(const Policy& a, const Policy& b) {
  EXPECT_EQ(a.plant, b.plant);
  EXPECT_EQ(a.version, b.version);
  ASSERT_EQ(a.rule_bases.size(), b.rule_bases.size());
  for (std::size_t i = 0; i < a.rule_bases.size(); ++i) {
    const RuleBase& x = a.rule_bases[i];
    const RuleBase& y = b.rule_bases[i];
    EXPECT_EQ(x.action, y.action);
    EXPECT_TRUE(bit_equal(x.alpha, y.alpha));
    ASSERT_EQ(x.rules.size(), y.rules.size());
    for (std::size_t r = 0; r < x.rules.size(); ++r) {
      EXPECT_TRUE(bit_equal(x.rules[r].output, y.rules[r].output));
      ASSERT_EQ(x.rules[r].dims.size(), y.rules[r].dims.size());
      for (std::size_t d = 0; d < x.rules[r].dims.size(); ++d) {
        EXPECT_EQ(x.rules[r].dims[d].input, y.rules[r].dims[d].input);
        EXPECT_TRUE(bit_equal(x.rules[r].dims[d].center, y.rules[r].dims[d].center));
        EXPECT_TRUE(bit_equal(x.rules[r].dims[d].sigma, y.rules[r].dims[d].sigma));
      }
    }
  }
}

TEST(PolicyJson, RoundTripIsBitExact) {
  RandomPolicyOptions options;
  options.rules_per_base = 5;
  options.inputs_per_rule = 7;
  options.center_low = -1e6;  // wide exponents exercise the shortest-repr writer
  options.center_high = 1e-3;
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    Policy policy = random_policy(ib_spec(), seed, options);
    policy.rule_bases[0].rules[0].dims[0].center = 5e-324;  // the smallest subnormal
    policy.rule_bases[0].rules[0].dims[0].sigma = 9.999999999999999e99;  // just under Limits::max_magnitude
    policy.version = UINT64_MAX;
    const std::string text = to_json(policy);
    const Policy back = parse_policy(text);
    expect_same(policy, back);
    EXPECT_EQ(to_json(back), text);
  }
}

TEST(PolicyJson, NestingIsBoundedWhereAProvenanceArrivesAsText) {
  Policy policy = random_policy(ib_spec(), 3, {});
  std::string deep = "{\"a\": ";
  for (int i = 0; i < 70; ++i) deep += "[";
  for (int i = 0; i < 70; ++i) deep += "]";
  policy.provenance_json = deep + "}";
  try {
    validate(policy, ib_spec());
    FAIL() << "a provenance nesting 71 levels passed";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("provenance"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nests deeper than 64 levels"), std::string::npos) << e.what();
  }
  policy.provenance_json = R"({"method": "fpsrl", "a": [[[[1]]]]})";
  EXPECT_NO_THROW(validate(policy, ib_spec()));
}

TEST(PolicyJson, FileRoundTripKeepsProvenance) {
  Policy policy = random_policy(cartpole_spec(), 42);
  policy.provenance_json = R"({"method":"fpsrl","seed":42,"data":{"transitions":10000}})";
  const std::string path = temp_path("roundtrip.json");
  write_policy_file(policy, path);
  const Policy back = read_policy_file(path);
  std::filesystem::remove(path);
  expect_same(policy, back);
  EXPECT_EQ(back.provenance_json, R"({"data":{"transitions":10000},"method":"fpsrl","seed":42})");
}

TEST(PolicyJson, FieldsAppearInReadingOrder) {
  const std::string text = to_json(random_policy(cartpole_spec(), 1));
  EXPECT_LT(text.find("\"format\""), text.find("\"plant\""));
  EXPECT_LT(text.find("\"plant\""), text.find("\"rule_bases\""));
  EXPECT_LT(text.find("\"input\""), text.find("\"center\""));
  EXPECT_LT(text.find("\"center\""), text.find("\"sigma\""));
}

// A minimal valid document with `body` spliced into the first rule base's first rule.
std::string doc_with_rule(const std::string& rule) {
  return R"({"format": "fuzzyrl.policy", "format_version": 1, "plant": "cartpole", "version": 3,
    "rule_bases": [{"action": "force", "alpha": 1.0, "rules": [)" +
         rule + "]}]}";
}
const std::string kGoodRule = R"({"output": 0.5, "dims": [{"input": "theta", "center": 0.1, "sigma": 0.4}]})";

struct BadFile {
  const char* name;
  std::string text;
  const char* path;    // expected ValidationError::path()
  const char* reason;  // expected substring of the reason
};

class PolicyJsonBadFiles : public ::testing::TestWithParam<BadFile> {};

TEST_P(PolicyJsonBadFiles, RejectedWithPathAndReason) {
  const BadFile& c = GetParam();
  try {
    parse_policy(c.text);
    FAIL() << "accepted: " << c.name;
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.path(), c.path) << e.what();
    EXPECT_NE(e.reason().find(c.reason), std::string::npos) << e.what();
  }
}

std::string rule_with_dim(const std::string& dim) { return R"({"output": 0.5, "dims": [)" + dim + "]}"; }

std::string many_rules(int n) {
  std::string rules;
  for (int i = 0; i < n; ++i) rules += (i ? "," : "") + kGoodRule;
  return rules;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, PolicyJsonBadFiles,
    ::testing::Values(
        BadFile{"truncated", doc_with_rule(kGoodRule).substr(0, 120), "", "malformed JSON"},
        BadFile{"not json", "policy: yes", "", "malformed JSON"},
        BadFile{"empty", "", "", "malformed JSON"},
        BadFile{"array document", "[1, 2]", "(document)", "expected an object, got array"},
        BadFile{"wrong format", R"({"format": "fuzzylite", "format_version": 1})", "format", "expected 'fuzzyrl.policy'"},
        BadFile{"future version", R"({"format": "fuzzyrl.policy", "format_version": 2})", "format_version",
                "expected 1, got 2"},
        BadFile{"missing plant", R"({"format": "fuzzyrl.policy", "format_version": 1})", "plant", "missing"},
        BadFile{"unknown plant",
                R"({"format": "fuzzyrl.policy", "format_version": 1, "plant": "mars", "version": 1, "rule_bases": []})",
                "plant", "unknown plant 'mars'"},
        BadFile{"negative version",
                R"({"format": "fuzzyrl.policy", "format_version": 1, "plant": "cartpole", "version": -1,
                    "rule_bases": []})",
                "version", "non-negative integer"},
        BadFile{"unknown top field", doc_with_rule(kGoodRule).substr(0, doc_with_rule(kGoodRule).size() - 1) +
                                         R"(, "comment": "x"})",
                "comment", "unknown field"},
        BadFile{"sigma as string", doc_with_rule(rule_with_dim(R"({"input": "theta", "center": 0, "sigma": "1"})")),
                "rule_bases[0].rules[0].dims[0].sigma", "expected a number, got string"},
        BadFile{"nan as string", doc_with_rule(rule_with_dim(R"({"input": "theta", "center": "nan", "sigma": 1})")),
                "rule_bases[0].rules[0].dims[0].center", "expected a number, got string"},
        BadFile{"NaN literal", doc_with_rule(rule_with_dim(R"({"input": "theta", "center": NaN, "sigma": 1})")), "",
                "malformed JSON"},
        BadFile{"huge exponent", doc_with_rule(rule_with_dim(R"({"input": "theta", "center": 1e999, "sigma": 1})")),
                "", "number overflow parsing '1e999'"},
        BadFile{"huge negative exponent",
                doc_with_rule(rule_with_dim(R"({"input": "theta", "center": -1e400, "sigma": 1})")), "",
                "number overflow"},
        BadFile{"negative sigma", doc_with_rule(rule_with_dim(R"({"input": "theta", "center": 0, "sigma": -0.5})")),
                "rule_bases[0].rules[0].dims[0].sigma", "must be > 0"},
        BadFile{"unknown input", doc_with_rule(rule_with_dim(R"({"input": "omega", "center": 0, "sigma": 1})")),
                "rule_bases[0].rules[0].dims[0].input", "unknown input 'omega'"},
        BadFile{"typo in field", doc_with_rule(rule_with_dim(R"({"input": "theta", "center": 0, "sigam": 1})")),
                "rule_bases[0].rules[0].dims[0].sigam", "unknown field"},
        BadFile{"missing sigma", doc_with_rule(rule_with_dim(R"({"input": "theta", "center": 0})")),
                "rule_bases[0].rules[0].dims[0].sigma", "missing"},
        BadFile{"input as number", doc_with_rule(rule_with_dim(R"({"input": 3, "center": 0, "sigma": 1})")),
                "rule_bases[0].rules[0].dims[0].input", "expected a string, got number"},
        BadFile{"dims not array", doc_with_rule(R"({"output": 0.5, "dims": {}})"), "rule_bases[0].rules[0].dims",
                "expected an array, got object"},
        BadFile{"output null", doc_with_rule(R"({"output": null, "dims": []})"), "rule_bases[0].rules[0].output",
                "expected a number, got null"},
        BadFile{"empty rule base", doc_with_rule(""), "rule_bases[0].rules", "at least one rule"},
        BadFile{"too many rules", doc_with_rule(many_rules(65)), "rule_bases[0].rules", "65 entries exceed the limit"},
        BadFile{"too many dims",
                doc_with_rule(rule_with_dim([] {
                  std::string dims;
                  for (int i = 0; i < 181; ++i) dims += (i ? "," : "") + std::string(R"({"input": "theta", "center": 0, "sigma": 1})");
                  return dims;
                }())),
                "rule_bases[0].rules[0].dims", "181 entries exceed the limit of 180"},
        BadFile{"deep nesting", std::string(200000, '[') + std::string(200000, ']'), "",
                "JSON nests deeper than 64 levels"},
        BadFile{"huge document", std::string(9u << 20, ' ') + "{}", "", "exceeds the limit"},
        BadFile{"provenance array", doc_with_rule(kGoodRule).substr(0, doc_with_rule(kGoodRule).size() - 1) +
                                        R"(, "provenance": [1]})",
                "provenance", "expected an object"}),
    test::CaseName());

TEST(PolicyJson, ParsesMinimalDocument) {
  const Policy policy = parse_policy(doc_with_rule(kGoodRule));
  EXPECT_EQ(policy.plant, "cartpole");
  EXPECT_EQ(policy.version, 3u);
  ASSERT_EQ(policy.rule_bases.size(), 1u);
  EXPECT_EQ(policy.rule_bases[0].rules[0].dims[0].sigma, 0.4);
  EXPECT_EQ(policy.provenance_json, "{}");
}

TEST(PolicyJson, FileErrorsNameTheFile) {
  const std::string missing = temp_path("does_not_exist.json");
  try {
    read_policy_file(missing);
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string bad = temp_path("bad.json");
  std::ofstream(bad) << doc_with_rule(rule_with_dim(R"({"input": "theta", "center": 0, "sigma": 0})"));
  try {
    read_policy_file(bad);
    FAIL();
  } catch (const ValidationError& e) {
    EXPECT_EQ(e.path(), bad + ": rule_bases[0].rules[0].dims[0].sigma") << e.what();
  }
  Limits small;
  small.max_file_bytes = 10;
  EXPECT_THROW(read_policy_file(bad, small), ValidationError);
  std::filesystem::remove(bad);
  // A byte-order mark (some editors write one) is skipped; a directory is named.
  const std::string bom = temp_path("bom.json");
  std::ofstream(bom) << "\xEF\xBB\xBF" << doc_with_rule(kGoodRule);
  EXPECT_NO_THROW(read_policy_file(bom));
  std::filesystem::remove(bom);
  const std::string dir = temp_path("policy_dir.json");
  std::filesystem::create_directories(dir);
  try {
    read_policy_file(dir);
    FAIL() << "a directory was read as a policy";
  } catch (const ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory, not a file"), std::string::npos) << e.what();
  }
  std::filesystem::remove(dir);
}

}  // namespace
}  // namespace fuzzyrl::policy
