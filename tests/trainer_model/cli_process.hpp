#pragma once
// The `fuzzyrl` CLI run as a real process in a folder of the test's own: stdout,
// stderr and the exit code of each run (the trainer_model CLI tests' fixture, over
// tests/support).
#include <filesystem>
#include <memory>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "tests/support/process.hpp"
#include "tests/support/temp_dir.hpp"

namespace fuzzyrl::testing {

using CliResult = test_support::CommandResult;

class CliProcessTest : public ::testing::Test {
 protected:
  // `name` makes the folder unique among the fixtures of one binary.
  explicit CliProcessTest(std::string name) : name_(std::move(name)) {}
  void SetUp() override {
    temp_ = std::make_unique<test_support::TempDir>(name_);
    dir_ = temp_->path();
  }
  void TearDown() override { temp_.reset(); }

  CliResult run(const std::string& args) const { return test_support::run_command(std::string(FUZZYRL_CLI) + " " + args); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  std::filesystem::path dir_;  // the test's own folder, removed after the test

 private:
  std::string name_;
  std::unique_ptr<test_support::TempDir> temp_;
};

}  // namespace fuzzyrl::testing
