// Config files: defaults, every shipped file loads, bad files name key and reason.
#include <gtest/gtest.h>

#include <filesystem>

#include "rt_controller/controller/config.hpp"

namespace fuzzyrl::controller {
namespace {

std::string error_of(const std::string& text) {
  try {
    parse_config(text, "t.toml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ControllerConfig, ParsesEveryKey) {
  const auto c = parse_config(R"(
plant = "ib"
rate_hz = 500
watchdog_periods = 20
safe_action = [0.0, 0.5, -0.5]
domain = 7
history = 30
publish_every_cycle = true
bumpless_max_step = 0.1
bumpless_actions = 5
lock_memory = false
priority = 80
cpu = 1
io_cpu = 0
transport = "shm"
action_reliable = false
status_rate_hz = 5
seconds = 2.5
trigger = "observation"
)",
                              "t.toml");
  EXPECT_EQ(c.plant, "ib");
  EXPECT_EQ(c.rate_hz, 500.0);
  EXPECT_EQ(c.watchdog_periods, 20);
  EXPECT_EQ(c.safe_action, (std::vector<double>{0.0, 0.5, -0.5}));
  EXPECT_EQ(c.domain, 7);
  EXPECT_TRUE(c.publish_every_cycle);
  EXPECT_EQ(c.priority, 80);
  EXPECT_EQ(c.cpu, 1);
  EXPECT_EQ(c.transport, "shm");
  EXPECT_FALSE(c.action_reliable);
  EXPECT_EQ(c.seconds, 2.5);
  EXPECT_EQ(c.trigger, Trigger::kObservation);
  EXPECT_EQ(parse_config("", "t.toml").trigger, Trigger::kTime) << "time-triggered unless asked";
}

TEST(ControllerConfig, TheDomainDefaultsToTheProjectsNotRos2s) {
  const ControllerConfig c = parse_config("plant = \"cartpole\"\n", "t.toml");
  EXPECT_EQ(c.domain, dds::kDefaultDomain);
  EXPECT_NE(c.domain, 0);
}

TEST(ControllerConfig, BadFilesNameTheKeyAndReason) {
  EXPECT_NE(error_of("plant = \"pendulum\"").find("t.toml: plant: unknown plant"), std::string::npos);
  EXPECT_NE(error_of("rate_hz = -1").find("rate_hz"), std::string::npos);
  EXPECT_NE(error_of("rate_hz = \"fast\"").find("rate_hz: expected a number"), std::string::npos);
  EXPECT_NE(error_of("watchdog_periods = 0").find("watchdog_periods"), std::string::npos);
  EXPECT_NE(error_of("safe_action = [1, 2]").find("safe_action: has 2 values"), std::string::npos);
  EXPECT_NE(error_of("safe_action = [100]").find("safe_action[0]"), std::string::npos);
  EXPECT_NE(error_of("domain = 500").find("domain"), std::string::npos);
  EXPECT_NE(error_of("transport = \"tcp\"").find("transport"), std::string::npos);
  EXPECT_NE(error_of("trigger = \"event\"").find("t.toml: trigger: must be \"time\" or \"observation\", got \"event\""),
            std::string::npos);
  EXPECT_NE(error_of("rate_hzz = 5").find("rate_hzz: unknown key"), std::string::npos);
  EXPECT_NE(error_of("plant = ").find("t.toml:1:"), std::string::npos) << "syntax errors give line and column";
  EXPECT_NE(error_of("priority = 1.5").find("priority: expected an integer"), std::string::npos);
  try {
    load_config("/nonexistent/controller.toml");
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/controller.toml: cannot open"), std::string::npos);
  }
  // A directory as the config used to run the controller on the defaults.
  const std::string dir = testing::TempDir() + "/config_is_a_directory";
  std::filesystem::create_directories(dir);
  try {
    load_config(dir);
    FAIL() << "a directory was read as a config";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + ": is a directory, not a file"), std::string::npos) << e.what();
  }
}

TEST(ControllerConfig, ShippedConfigsLoad) {
  const std::filesystem::path dir = std::filesystem::path(FUZZYRL_SOURCE_DIR) / "config" / "controller";
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    EXPECT_NO_THROW(load_config(entry.path().string())) << entry.path();
    ++n;
  }
  EXPECT_GE(n, 2);
}

}  // namespace
}  // namespace fuzzyrl::controller
