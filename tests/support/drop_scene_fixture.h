#pragma once
// A cli test fixture: a temporary folder holding the small 16^3 drop scene
// (write_small_drop_scene) and the path of the output the test's command may write there.
#include <filesystem>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "tests/support/cli.h"

namespace lbmtrace::test {

class SmallDropSceneTest : public ::testing::Test {
  protected:
    /// The folder is named after `prefix`; `out` is `output_name` in it.
    SmallDropSceneTest(const std::string& prefix, std::string output_name)
        : temp(prefix), output_name_(std::move(output_name)) {}

    void SetUp() override {
        ASSERT_FALSE(temp.path().empty());
        dir = temp.path();
        scene = write_small_drop_scene(dir);  // 16^3 cells
        out = dir / output_name_;
    }

    TempDir temp;
    std::filesystem::path dir, scene, out;

  private:
    std::string output_name_;
};

}  // namespace lbmtrace::test
