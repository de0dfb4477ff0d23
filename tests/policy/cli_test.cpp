// The `fuzzyrl policy` command line, run as a real process: outputs, JSON, exit codes.
#include <algorithm>
#include <sstream>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

namespace test_support = fuzzyrl::test_support;
using Result = test_support::CommandResult;
using test_support::read_file;

fs::path work_dir() {
  static const fs::path dir = test_support::process_temp_dir("policy_cli");
  return dir;
}

// Removes the work directory when the tests end (a gtest environment rather than a
// static destructor, so nothing runs after the test framework has torn down).
class CleanupEnvironment : public testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(work_dir(), ec);
  }
};
testing::Environment* const kCleanup = testing::AddGlobalTestEnvironment(new CleanupEnvironment);

Result run(const std::string& args) { return test_support::run_command(std::string(FUZZYRL_CLI) + " " + args); }

std::string policy_file() {
  const std::string path = (work_dir() / "p.json").string();
  const Result r = run("policy random --plant cartpole --seed 9 --rules 3 --inputs-per-rule 2 --out " + path);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return path;
}

TEST(PolicyCli, ShowJsonIsOneObjectWithComplexity) {
  const Result r = run("policy show --json " + policy_file());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);  // throws unless exactly one JSON document
  EXPECT_EQ(j["complexity"], 1 + 3 * (11 + 10));
  EXPECT_EQ(j["plant"], "cartpole");
  const Result text = run("policy show " + policy_file());
  EXPECT_NE(text.out.find("THEN force"), std::string::npos) << text.out;
}

TEST(PolicyCli, ValidateExitsOneWithReason) {
  const Result ok = run("policy validate --json " + policy_file());
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_EQ(nlohmann::json::parse(ok.out)["valid"], true);
  const Result wrong = run("policy validate --plant ib --json " + policy_file());
  EXPECT_EQ(wrong.exit_code, 1);
  const auto j = nlohmann::json::parse(wrong.out);
  EXPECT_EQ(j["valid"], false);
  EXPECT_NE(j["error"].get<std::string>().find("expected 'ib'"), std::string::npos);
}

TEST(PolicyCli, EvalPrintsOneActionRowPerState) {
  const fs::path csv = work_dir() / "states.csv";
  std::ofstream(csv) << "theta,theta_dot,rho,rho_dot\n0.1,0.2,0.3,0.4\n-1,0,2,0.5\n3.1,1,1,1\n";
  const Result r = run("policy eval " + policy_file() + " --input " + csv.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.substr(0, 6), "force\n");
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 4);
  const Result j = run("policy eval --json --weighted-average " + policy_file() + " --input " + csv.string());
  ASSERT_EQ(j.exit_code, 0) << j.err;
  const auto doc = nlohmann::json::parse(j.out);
  EXPECT_EQ(doc["columns"][0], "force_average");
  EXPECT_EQ(doc["rows"].size(), 3u);
}

TEST(PolicyCli, BadInputsExitTwoNamingTheProblem) {
  const fs::path csv = work_dir() / "bad.csv";
  std::ofstream(csv) << "theta,theta_dot,rho,rho_dot\n0.1,abc,0.3,0.4\n";
  const Result r = run("policy eval " + policy_file() + " --input " + csv.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.csv:2: column 'theta_dot': 'abc' is not a number"), std::string::npos) << r.err;
  const fs::path broken = work_dir() / "broken.json";
  std::ofstream(broken) << R"({"format": "fuzzyrl.policy", "format_version": 1, "plant": "cartpole", "version": 1,
    "rule_bases": [{"action": "force", "alpha": 1, "rules": [{"output": 0, "dims": [{"input": "theta", "center": 0, "sigma": -1}]}]}]})";
  const Result b = run("policy show " + broken.string());
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_NE(b.err.find("rule_bases[0].rules[0].dims[0].sigma: must be > 0"), std::string::npos) << b.err;
  const Result f = run("policy export --format xml " + policy_file());
  EXPECT_EQ(f.exit_code, 2);
}

// A provenance nesting 100,000 arrays (200 KB) used to overflow the stack (SIGSEGV)
// where it was dumped: every command that reads the policy now refuses it.
TEST(PolicyCli, ADeeplyNestedProvenanceIsRefusedNotACrash) {
  std::string doc = read_file(policy_file());
  const auto end = doc.rfind('}');
  ASSERT_NE(end, std::string::npos);
  doc = doc.substr(0, end) + R"(, "provenance": {"a": )" + std::string(100000, '[') + std::string(100000, ']') + "}}";
  const fs::path deep = work_dir() / "deep.json";
  std::ofstream(deep) << doc;
  // validate reports an invalid policy (exit 1, on stdout); the others refuse their input (exit 2).
  for (const char* cmd : {"policy validate ", "policy show ", "policy export --format fcl "}) {
    const Result r = run(cmd + deep.string());
    EXPECT_EQ(r.exit_code, std::string(cmd) == "policy validate " ? 1 : 2) << cmd << r.err;
    EXPECT_NE((r.out + r.err).find("nests deeper than 64 levels"), std::string::npos) << cmd << r.out << r.err;
  }
}

// Unsigned options used to wrap a negative value (`--iterations -1` ran for ever,
// `--particles -5` died in std::vector); unbounded ones now have upper bounds.
TEST(PolicyCli, NegativeAndUnboundedNumbersAreRefusedByName) {
  const struct {
    std::string args;
    const char* option;
    const char* reason;
  } cases[] = {
      {"fpsrl --plant cartpole --model m.json --rules 2 --out p.json --iterations -1", "--iterations", "must not be negative"},
      {"fpsrl --plant cartpole --model m.json --rules 2 --out p.json --seed -1", "--seed", "must not be negative"},
      {"fpsrl --plant cartpole --model m.json --rules 2 --out p.json --particles -5", "--particles", "must not be negative"},
      {"fpsrl --plant cartpole --model m.json --rules 2 --out p.json --threads 100000", "--threads", "not in range 0 to 1024"},
      {"policy export --format fcl --fcl-points 10000000 " + policy_file(), "--fcl-points", "not in range 3 to 100000"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args);
    EXPECT_NE(r.exit_code, 0) << c.args;
    EXPECT_NE(r.err.find(c.option), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.reason), std::string::npos) << c.args << ": " << r.err;
  }
}

TEST(PolicyCli, ExportWritesFclAndFll) {
  const Result fcl = run("policy export --format fcl " + policy_file());
  ASSERT_EQ(fcl.exit_code, 0) << fcl.err;
  EXPECT_NE(fcl.out.find("FUNCTION_BLOCK"), std::string::npos);
  const std::string out = (work_dir() / "p.fll").string();
  const Result fll = run("policy export --format fll --exact-weights " + policy_file() + " --out " + out);
  ASSERT_EQ(fll.exit_code, 0) << fll.err;
  EXPECT_NE(read_file(out).find(" with "), std::string::npos);
}

}  // namespace

namespace {

// A front file as `fuzzyrl fgprl --out` writes it (format "fuzzyrl.fgprl_front"), its
// members' policies made by `policy random` (the search itself is tested elsewhere).
std::string front_file() {
  nlohmann::json members = nlohmann::json::array();
  for (const char* rules : {"1", "3"}) {
    const std::string path = (work_dir() / (std::string("m") + rules + ".json")).string();
    const Result r = run(std::string("policy random --plant cartpole --seed 4 --rules ") + rules +
                         " --inputs-per-rule 2 --out " + path);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto policy = nlohmann::json::parse(read_file(path));
    const Result shown = run("policy show --json " + path);
    const int c = nlohmann::json::parse(shown.out)["complexity"].get<int>();
    members.push_back({{"complexity", c}, {"model_fitness", -90.0 - std::stoi(rules)}, {"real_fitness", -95.0},
                       {"policy", policy}});
  }
  const std::string path = (work_dir() / "front.json").string();
  std::ofstream(path) << nlohmann::json{{"format", "fuzzyrl.fgprl_front"}, {"format_version", 1}, {"plant", "cartpole"},
                                        {"members", members}, {"curve", nlohmann::json::array()}}
                             .dump(1);
  return path;
}

}  // namespace

TEST(PolicyCli, FrontMembersAreReadByComplexity) {
  const std::string front = front_file();
  const auto members = nlohmann::json::parse(read_file(front))["members"];
  const std::string c = std::to_string(members[1]["complexity"].get<int>());
  // Without --member: the members are listed, a usage error (exit 2), not "curve: unknown field".
  const Result list = run("policy show " + front);
  EXPECT_EQ(list.exit_code, 2);
  EXPECT_NE(list.err.find("FGPRL front of 2 members"), std::string::npos) << list.err;
  EXPECT_NE(list.err.find("--member " + c), std::string::npos) << list.err;
  const Result show = run("policy show --json " + front + " --member " + c);
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_EQ(nlohmann::json::parse(show.out)["complexity"].get<int>(), std::stoi(c));
  const Result valid = run("policy validate --json " + front + " --member " + c);
  ASSERT_EQ(valid.exit_code, 0) << valid.err;
  EXPECT_EQ(nlohmann::json::parse(valid.out)["valid"], true);
  EXPECT_EQ(nlohmann::json::parse(valid.out)["member"].get<int>(), std::stoi(c));
  const Result fcl = run("policy export --format fcl " + front + " --member " + c);
  ASSERT_EQ(fcl.exit_code, 0) << fcl.err;
  EXPECT_NE(fcl.out.find("FUNCTION_BLOCK"), std::string::npos);
  const fs::path csv = work_dir() / "front_states.csv";
  std::ofstream(csv) << "theta,theta_dot,rho,rho_dot\n0.1,0.2,0.3,0.4\n";
  const Result eval = run("policy eval " + front + " --member " + c + " --input " + csv.string());
  ASSERT_EQ(eval.exit_code, 0) << eval.err;
  EXPECT_EQ(std::count(eval.out.begin(), eval.out.end(), '\n'), 2);
  const Result missing = run("policy show " + front + " --member 99999");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("no member of complexity 99999"), std::string::npos) << missing.err;
  const Result not_front = run("policy show " + policy_file() + " --member 3");
  EXPECT_EQ(not_front.exit_code, 2);
  EXPECT_NE(not_front.err.find("is a policy file, not an FGPRL front"), std::string::npos) << not_front.err;
}

TEST(PolicyCli, ExitCodesAreTheDocumentedOnesAndJsonErrorsAreOneObject) {
  EXPECT_EQ(run("policy show --no-such-option x").exit_code, 2) << "an unknown option (CLI11 said 109)";
  EXPECT_EQ(run("policy").exit_code, 2) << "a missing subcommand (CLI11 said 106)";
  EXPECT_EQ(run("--help").exit_code, 0);
  const Result help = run("--help");
  EXPECT_NE(help.out.find("Exit codes (every subcommand): 0 ok; 1 a check failed"), std::string::npos) << help.out;
  const Result bad = run("policy show --json " + (work_dir() / "absent.json").string());
  EXPECT_EQ(bad.exit_code, 2);
  const auto j = nlohmann::json::parse(bad.out);  // exactly one JSON document on stdout
  EXPECT_EQ(j["exit_code"], 2);
  EXPECT_EQ(j["command"], "fuzzyrl policy show");
  EXPECT_NE(j["error"].get<std::string>().find("absent.json"), std::string::npos) << j.dump();
  const Result parse = run("policy show --json --bogus");
  EXPECT_EQ(parse.exit_code, 2);
  EXPECT_EQ(nlohmann::json::parse(parse.out)["exit_code"], 2);
}

TEST(PolicyCli, VersionNamesTheCommitCompilerAndFlags) {
  const Result r = run("version --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"version", "commit", "build_type", "compiler", "cxx_flags", "native", "vector_isa"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  const std::string commit = j["commit"].get<std::string>();
  const bool hex = commit.size() >= 40 && commit.substr(0, 40).find_first_not_of("0123456789abcdef") == std::string::npos;
  EXPECT_TRUE(hex || commit.rfind("unknown", 0) == 0) << commit;
  EXPECT_FALSE(j["compiler"].get<std::string>().empty());
}

// The help of every subcommand (found from `fuzzyrl --help` down) shows the default of
// every numeric option that is not required: CLI11's "=VALUE", or the text says it.
// The top-level help lists the environment variables.
std::vector<std::string> subcommands_of(const std::string& help) {
  std::vector<std::string> names;
  const auto at = help.find("Subcommands:");
  if (at == std::string::npos) return names;
  std::istringstream lines(help.substr(at));
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    if (line.rfind("  ", 0) != 0 || line.size() < 3 || line[2] == ' ') continue;
    names.push_back(line.substr(2, line.find(' ', 2) - 2));
  }
  return names;
}

void expect_numeric_defaults(const std::string& path, int& checked) {
  const Result r = run(path + " --help");
  ASSERT_EQ(r.exit_code, 0) << path;
  // One entry per option: its line and the indented continuation lines.
  std::vector<std::string> entries;
  std::istringstream lines(r.out.substr(0, r.out.find("Subcommands:")));
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("  -", 0) == 0) entries.push_back(line);
    else if (!entries.empty() && line.rfind("     ", 0) == 0) entries.back() += " " + line;
  }
  for (const std::string& e : entries) {
    std::istringstream words(e);
    std::string name, type;
    words >> name >> type;
    const bool numeric = type.rfind("INT", 0) == 0 || type.rfind("UINT", 0) == 0 || type.rfind("FLOAT", 0) == 0;
    if (!numeric || e.find("REQUIRED") != std::string::npos) continue;
    ++checked;
    // CLI11 writes the default after the type ("INT:INT in [0 - 1024]=0").
    bool shown = e.find("default") != std::string::npos;
    for (std::size_t at = e.find('='); at != std::string::npos && !shown; at = e.find('=', at + 1)) {
      shown = at + 1 < e.size() && e[at + 1] != ' ';
    }
    EXPECT_TRUE(shown) << path << ": " << e;
  }
  for (const std::string& sub : subcommands_of(r.out)) expect_numeric_defaults(path + " " + sub, checked);
}

TEST(PolicyCli, HelpShowsEveryDefaultAndTheEnvironment) {
  int checked = 0;
  const Result top = run("--help");
  for (const std::string& sub : subcommands_of(top.out)) expect_numeric_defaults(sub, checked);
  EXPECT_GT(checked, 100) << "the walk reached the subcommands' options";
  for (const char* var : {"FUZZYRL_DOMAIN", "FUZZYRL_DDS_PROFILE", "FUZZYRL_DDS_SECURITY", "FUZZYRL_SECURITY_DIR",
                          "FUZZYRL_RANK_TIMEOUT", "FUZZYRL_RUNS"}) {
    EXPECT_NE(top.out.find(var), std::string::npos) << var;
  }
}
