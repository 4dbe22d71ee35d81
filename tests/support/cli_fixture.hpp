// Test helper: a fixture for tests that run the real `unstuck` binary in a scratch directory of
// their own.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "cli_process.hpp"
#include "scratch_dir.hpp"

namespace unstuck::testing {

/// Each test gets an empty directory named PREFIX + the test's name (removed after a test that
/// passed, kept to look at after one that failed); run() runs the CLI in it with a deadline.
class CliDirTest : public ::testing::Test {
 protected:
  CliDirTest(std::string prefix, int timeout_seconds)
      : prefix_(std::move(prefix)), timeout_seconds_(timeout_seconds) {}

  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = scratch_dir(prefix_ + info->name());
  }
  void TearDown() override {
    if (!HasFailure()) std::filesystem::remove_all(dir_);
  }

  std::filesystem::path path(const std::string& name) const { return dir_ / name; }
  CliResult run(const std::vector<std::string>& args) const {
    return run_cli(args, dir_, timeout_seconds_);
  }

  std::filesystem::path dir_;

 private:
  std::string prefix_;
  int timeout_seconds_;
};

}  // namespace unstuck::testing
