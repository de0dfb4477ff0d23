// `fuzzyrl bench soak` for a few seconds as a real process: the controller and the
// plant node are real processes over real Fast DDS; every version the publisher swapped
// in is accounted for (live, or rejected with the controller's reason), no invalid one
// ever ran, and the figures and files the 10-minute soak reports are there. (Whether the
// resident sets stay flat is what the long soak measures; a few seconds cannot tell.)
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace fs = std::filesystem;

namespace {

TEST(BenchSoak, EveryVersionIsLiveOrRejectedWithAReasonAndNoneIsLost) {
  const fs::path dir = fs::temp_directory_path() / ("fuzzyrl_soak_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string cmd = std::string("timeout -k 5 90 ") + FUZZYRL_BIN +
                          " bench soak --minutes 0.15 --warmup 3 --bare-seconds 1 --domain 198 --run-dir " +
                          (dir / "run").string() + " --json > " + (dir.string() + ".json") + " 2> " +
                          (dir.string() + ".err");
  fs::create_directories(dir);
  const int status = std::system(cmd.c_str());
  std::ifstream out(dir.string() + ".json");
  std::stringstream text;
  text << out.rdbuf();
  std::ifstream err_in(dir.string() + ".err");
  std::stringstream err;
  err << err_in.rdbuf();
  ASSERT_TRUE(WIFEXITED(status)) << err.str();
  ASSERT_NE(WEXITSTATUS(status), 124) << "the soak did not end by itself: " << err.str();
  const nlohmann::json j = nlohmann::json::parse(text.str());
  const auto& v = j["versions"];
  EXPECT_GE(v["published"].get<int>(), 60) << "a version every 100 ms for 9 s";
  EXPECT_EQ(v["published_invalid"].get<int>(), v["published"].get<int>() / 10);
  EXPECT_TRUE(v["lost"].empty()) << v.dump();
  EXPECT_TRUE(v["invalid_live"].empty()) << v.dump();
  EXPECT_TRUE(v["valid_rejected"].empty()) << v.dump();
  EXPECT_EQ(v["live"], v["published_valid"]);
  EXPECT_EQ(v["rejected_with_reason"], v["published_invalid"]);
  EXPECT_NE(v["a_rejection_reason"].get<std::string>().find("unknown input 'omega'"), std::string::npos) << v.dump();
  EXPECT_EQ(j["verdict"]["none_lost"], true);
  for (const char* p : {"controller", "plant", "publisher"}) {
    EXPECT_GT(j["rss"][p]["after_warmup_kib"].get<double>(), 0.0) << p;
  }
  EXPECT_GT(j["controller"]["cycles"].get<double>(), 5000.0);
  EXPECT_TRUE(j["bare_loop_misses_per_s"].contains("before"));
  EXPECT_TRUE(fs::exists(dir / "run" / "rss.csv"));
  EXPECT_TRUE(fs::exists(dir / "run" / "soak.json"));
  EXPECT_TRUE(fs::exists(dir / "run" / "rss.png")) << "the plot";
  fs::remove_all(dir);
  fs::remove(dir.string() + ".json");
  fs::remove(dir.string() + ".err");
}

}  // namespace
