// sceneAtShotTime (scene.h; docs/scene-format.md, "Shots"): the waves advance with the shot, the
// camera passes through its keyframes exactly, moves smoothly (C1) between them, holds outside
// them, and an interpolated camera that degenerates is named.
#include <gtest/gtest.h>

#include <cmath>

#include "lightshafts/scene.h"

namespace {

using namespace lightshafts;

Scene shot() {
  Scene s = defaultScene();
  s.surface.time = 2.0;
  s.camera.keyframes = {{0.0, {0, 0, -8}, {10, 0, -3}, 60.0},
                        {1.0, {2, 1, -7}, {10, 2, -3}, 45.0},
                        {3.0, {3, -1, -6}, {12, 0, -2}, 50.0},
                        {3.5, {5, 0, -6}, {14, 0, -2}, 50.0}};
  validateScene(s);
  return s;
}

TEST(Shot, WavesAdvanceFromSurfaceTimeAndTheResultIsAStillScene) {
  const Scene s = sceneAtShotTime(shot(), 1.25);
  EXPECT_DOUBLE_EQ(s.surface.time, 3.25);
  EXPECT_TRUE(s.camera.keyframes.empty());
  EXPECT_NO_THROW(validateScene(s));
  Scene still = defaultScene();
  const Scene same = sceneAtShotTime(still, 0.5);  // no keyframes: the fixed camera
  EXPECT_EQ(same.camera.position, still.camera.position);
  EXPECT_DOUBLE_EQ(same.surface.time, still.surface.time + 0.5);
}

TEST(Shot, PassesThroughEveryKeyframeAndHoldsOutsideThem) {
  const Scene base = shot();
  for (const CameraKeyframe& k : base.camera.keyframes) {
    const Scene s = sceneAtShotTime(base, k.time);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(s.camera.position[c], k.position[c], 1e-12) << k.time;
      EXPECT_NEAR(s.camera.lookAt[c], k.lookAt[c], 1e-12) << k.time;
    }
    EXPECT_NEAR(s.camera.fovYDeg, k.fovYDeg, 1e-12);
  }
  const Scene after = sceneAtShotTime(base, 100.0);
  EXPECT_EQ(after.camera.position, base.camera.keyframes.back().position);
  Scene late = base;
  for (CameraKeyframe& k : late.camera.keyframes) k.time += 1.0;
  EXPECT_EQ(sceneAtShotTime(late, 0.5).camera.position, late.camera.keyframes.front().position);
}

// Position and velocity are continuous at the interior keyframes (one-sided finite differences
// agree), and the path stays near the chords (no wild overshoot).
TEST(Shot, MotionIsSmoothAcrossKeyframes) {
  const Scene base = shot();
  const double h = 1e-6;
  for (size_t i = 1; i + 1 < base.camera.keyframes.size(); ++i) {
    const double t = base.camera.keyframes[i].time;
    const Scene a = sceneAtShotTime(base, t - h), m = sceneAtShotTime(base, t), b = sceneAtShotTime(base, t + h);
    for (int c = 0; c < 3; ++c) {
      const double left = (m.camera.position[c] - a.camera.position[c]) / h;
      const double right = (b.camera.position[c] - m.camera.position[c]) / h;
      EXPECT_NEAR(left, right, 1e-4) << "keyframe " << i << " axis " << c;
    }
  }
  for (double t = 0.0; t <= 3.5; t += 0.01) {
    const Scene s = sceneAtShotTime(base, t);
    EXPECT_GE(s.camera.fovYDeg, 45.0 - 1e-12);
    EXPECT_LE(s.camera.fovYDeg, 60.0 + 1e-12);
    EXPECT_LT(std::abs(s.camera.position[0] - 2.5), 3.0) << t;  // keyframes span x in [0, 5], y in [-1, 1], z in [-8, -6]
    EXPECT_LT(std::abs(s.camera.position[1]), 1.5) << t;
    EXPECT_LT(std::abs(s.camera.position[2] + 7.0), 1.5) << t;
  }
}

TEST(Shot, BadTimesAndDegenerateInterpolationAreNamed) {
  const Scene base = shot();
  EXPECT_THROW(sceneAtShotTime(base, -1.0), SceneError);
  EXPECT_THROW(sceneAtShotTime(base, std::nan("")), SceneError);
  Scene meet = defaultScene();
  meet.camera.keyframes = {{0.0, {0, 0, -5}, {1, 0, -5}, 60.0}, {1.0, {1, 0, -5}, {0, 0, -5}, 60.0}};
  validateScene(meet);
  try {
    sceneAtShotTime(meet, 0.5);
    ADD_FAILURE() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("camera.keyframes: at shot time 0.5 s", 0), 0u) << e.what();
  }
  // Keyframe validation in code as in files.
  Scene bad = shot();
  bad.camera.keyframes[2].time = 0.5;
  EXPECT_THROW(validateScene(bad), SceneError);
  bad = shot();
  bad.camera.keyframes[1].fovYDeg = 0.0;
  EXPECT_THROW(validateScene(bad), SceneError);
  bad = shot();
  bad.camera.keyframes[0].position = {1e9, 0, 0};
  EXPECT_THROW(validateScene(bad), SceneError);
}

}  // namespace
