#pragma once
// A GoogleTest fixture with an OSMesa context current for each test (the renderer draws
// into the current context).
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "tourgen/renderer/renderer.h"

namespace tourgen::test {

class GLTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    gl_ = GLContext::create(why);
    ASSERT_TRUE(gl_) << why;
  }
  std::unique_ptr<GLContext> gl_;
};

}  // namespace tourgen::test
