// StageTimes and ScopedStageTimer (base/stage_timer.h): labels in the order their stages
// began, a label recorded again adds, and a stage left by an exception still records.
#include <gtest/gtest.h>

#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tourgen/base/stage_timer.h"

namespace tourgen {
namespace {

std::vector<std::string> labels(const StageTimes& times) {
  std::vector<std::string> out;
  for (const auto& e : times.entries()) out.push_back(e.first);
  return out;
}

void sleepMs(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

TEST(StageTimes, AddsUnderALabelInFirstRecordedOrder) {
  StageTimes times;
  EXPECT_EQ(times.seconds("load"), 0);
  EXPECT_FALSE(times.has("load"));
  times.add("load", 1.5);
  times.add("guide", 0.25);
  times.add("load", 0.5);
  EXPECT_EQ(labels(times), (std::vector<std::string>{"load", "guide"}));
  EXPECT_DOUBLE_EQ(times.seconds("load"), 2.0);
  EXPECT_DOUBLE_EQ(times.seconds("guide"), 0.25);
  EXPECT_TRUE(times.has("guide"));
  times.clear();
  EXPECT_TRUE(times.entries().empty());
  EXPECT_EQ(times.seconds("load"), 0);
}

TEST(ScopedStageTimer, NestedStagesAfterTheOneEnclosingThem) {
  StageTimes times;
  {
    const ScopedStageTimer outer(times, "camera");
    sleepMs(2);
    {
      const ScopedStageTimer inner(times, "distance_map");
      sleepMs(5);
    }
    EXPECT_TRUE(times.has("camera"));  // its place taken when it began
    EXPECT_EQ(times.seconds("camera"), 0);
    EXPECT_GE(times.seconds("distance_map"), 0.004);
  }
  const ScopedStageTimer after(times, "checks");
  EXPECT_EQ(labels(times), (std::vector<std::string>{"camera", "distance_map", "checks"}));
  EXPECT_GE(times.seconds("camera"), times.seconds("distance_map"));
  EXPECT_GE(times.seconds("camera"), 0.006);
}

TEST(ScopedStageTimer, ALabelTimedAgainAdds) {
  StageTimes times;
  for (int k = 0; k < 3; ++k) {
    const ScopedStageTimer timer(times, "replan_camera");
    sleepMs(2);
  }
  EXPECT_EQ(labels(times), (std::vector<std::string>{"replan_camera"}));
  EXPECT_GE(times.seconds("replan_camera"), 0.005);
}

TEST(ScopedStageTimer, AStageThatThrowsStillRecords) {
  StageTimes times;
  try {
    const ScopedStageTimer timer(times, "files");
    sleepMs(3);
    throw std::runtime_error("disk full");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(labels(times), (std::vector<std::string>{"files"}));
  EXPECT_GE(times.seconds("files"), 0.002);
}

}  // namespace
}  // namespace tourgen
