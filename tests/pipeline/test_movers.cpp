// world.movers (pipeline/movers.h): the closed form at its boundaries, and the movers as
// animated objects of a scene whose evaluation (scene/animation.h) puts them where it says.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "test_paths.h"
#include "tourgen/pipeline/movers.h"
#include "tourgen/scene/load.h"

namespace tourgen {
namespace {

constexpr double kPi = 3.141592653589793;

/// |a - b| as angles (the nearer way round).
double angleGap(double a, double b) { return std::fabs(std::remainder(a - b, 2 * kPi)); }

MoverSpec mover(std::vector<std::pair<double, double>> path, double speed, bool loop, double start) {
  MoverSpec m;
  m.label = "m";
  m.size_m[0] = 1.2, m.size_m[1] = 0.5, m.size_m[2] = 0.8;
  m.path_xz_m = std::move(path);
  m.speed_mps = speed, m.loop = loop, m.start_s = start;
  return m;
}

void expectPose(const MoverSpec& m, double t, double x, double z, double heading, bool moving) {
  SCOPED_TRACE("t = " + std::to_string(t));
  const MoverPose p = moverPose(m, t);
  EXPECT_NEAR(p.x_m, x, 1e-12);
  EXPECT_NEAR(p.z_m, z, 1e-12);
  EXPECT_LT(angleGap(p.heading_rad, heading), 1e-12) << p.heading_rad << " vs " << heading;
  EXPECT_EQ(p.moving, moving);
}

TEST(Movers, APathOnceAtItsBoundaries) {
  // 4 m along +x, then 3 m along +z, at 2 m/s from t = 5: the corner at 7, the end at 8.5.
  const MoverSpec m = mover({{0, 0}, {4, 0}, {4, 3}}, 2, false, 5);
  EXPECT_DOUBLE_EQ(moverCycle_s(m), 3.5);
  const double along_z = -kPi / 2;  // +z is -v on the map: heading -90°
  expectPose(m, -100, 0, 0, 0, false);  // before the start it waits at the first point, facing along
  expectPose(m, std::nextafter(5.0, 0.0), 0, 0, 0, false);
  expectPose(m, 5, 0, 0, 0, true);  // at the start exactly it is leaving
  expectPose(m, 6, 2, 0, 0, true);
  expectPose(m, 7, 4, 0, along_z, true);  // at the vertex exactly it already faces the next segment
  expectPose(m, 7.75, 4, 1.5, along_z, true);
  expectPose(m, 8.5, 4, 3, along_z, false);  // the end: stopped, facing along the last segment
  expectPose(m, 8.5 + 6, 4, 3, along_z, false);  // "one loop later": it stays
  expectPose(m, 1e9, 4, 3, along_z, false);
  expectPose(m, std::nan(""), 0, 0, 0, false);
}

TEST(Movers, ALoopAtItsBoundaries) {
  // The same path looped: the closing segment (4, 3) -> (0, 0) is 5 m; a round is 12 m, 6 s.
  const MoverSpec m = mover({{0, 0}, {4, 0}, {4, 3}}, 2, true, 5);
  EXPECT_DOUBLE_EQ(moverCycle_s(m), 6);
  const double along_z = -kPi / 2, closing = std::atan2(3.0, -4.0);
  expectPose(m, 0, 0, 0, 0, false);
  expectPose(m, 5, 0, 0, 0, true);
  expectPose(m, 7, 4, 0, along_z, true);
  expectPose(m, 8.5, 4, 3, closing, true);         // the last point is a corner of the loop
  expectPose(m, 8.5 + 1.25, 2, 1.5, closing, true);  // half way back
  expectPose(m, 11, 0, 0, 0, true);                // one loop later: the first point, facing along again
  expectPose(m, 11 + 2, 4, 0, along_z, true);
  expectPose(m, 5 + 60 + 1, 2, 0, 0, true);        // ten rounds later
}

/// A scene of one static box object (the model), and the movers' objects found in it.
Scene oneBoxScene() {
  Scene s;
  s.objects.push_back({"Model"});
  s.materials.push_back({});
  for (int k = 0; k < 9; ++k) s.positions.push_back(static_cast<float>(k)), s.normals.push_back(k % 3 == 1 ? 1.0f : 0.0f);
  s.object_ids.push_back(0);
  s.material_ids.push_back(0);
  return s;
}

struct RestShape {
  double centre[3] = {0, 0, 0};
  std::size_t triangles = 0;
};

/// The centre of object `object`'s rest triangles (the middle of their bounding box: both
/// shapes are symmetric about their centre).
RestShape restShape(const Scene& s, std::uint32_t object) {
  RestShape r;
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t t = 0; t < s.triangleCount(); ++t) {
    if (s.object_ids[t] != object) continue;
    ++r.triangles;
    for (int v = 0; v < 9; ++v) lo[v % 3] = std::min(lo[v % 3], double(s.positions[9 * t + v])), hi[v % 3] = std::max(hi[v % 3], double(s.positions[9 * t + v]));
  }
  for (int k = 0; k < 3; ++k) r.centre[k] = 0.5 * (lo[k] + hi[k]);
  return r;
}

void apply(const Mat4d& d, const double* p, double w, double* out) {
  for (int r = 0; r < 3; ++r) out[r] = d.m[r] * p[0] + d.m[4 + r] * p[1] + d.m[8 + r] * p[2] + d.m[12 + r] * w;
}

/// The largest gaps between what evaluateAt does to each mover's rest centre and heading and
/// what moverPose says, over `times`; heading skipped within 1e-4 s of a vertex's time (the jump
/// falls within float rounding of it). Height checked too (the centre stays at floor + h / 2).
struct Gaps {
  double position_m = 0, heading_rad = 0, height_m = 0;
};
Gaps gapsOver(const Scene& s, const std::vector<MoverSpec>& movers, std::uint32_t first_object, double floor_y,
              const std::vector<double>& times) {
  Gaps g;
  AnimPose pose;
  for (std::size_t k = 0; k < movers.size(); ++k) {
    const MoverSpec& m = movers[k];
    const std::uint32_t object = first_object + static_cast<std::uint32_t>(k);
    const RestShape rest = restShape(s, object);
    const int node = s.animation.object_node[object];
    const MoverPose at_rest = moverPose(m, -1e9);
    const double dir[3] = {std::cos(at_rest.heading_rad), 0, -std::sin(at_rest.heading_rad)};
    // The vertices' times in every pass the times reach.
    std::vector<double> vertex_times;
    const double cycle = moverCycle_s(m);
    for (int pass = 0; pass < (m.loop ? 20 : 1); ++pass) {
      double s_m = 0;
      vertex_times.push_back(m.start_s + pass * cycle);
      for (std::size_t i = 0; i + 1 < m.path_xz_m.size() + (m.loop ? 1 : 0); ++i) {
        const auto& a = m.path_xz_m[i];
        const auto& b = m.path_xz_m[(i + 1) % m.path_xz_m.size()];
        s_m += std::hypot(b.first - a.first, b.second - a.second);
        vertex_times.push_back(m.start_s + pass * cycle + s_m / m.speed_mps);
      }
    }
    for (double t : times) {
      evaluateAt(s.animation, t, pose);
      const Mat4d& d = pose.node_delta[static_cast<std::size_t>(node)];
      double c[3], h[3];
      apply(d, rest.centre, 1, c);
      apply(d, dir, 0, h);
      const MoverPose p = moverPose(m, t);
      g.position_m = std::max(g.position_m, std::hypot(c[0] - p.x_m, c[2] - p.z_m));
      g.height_m = std::max(g.height_m, std::fabs(c[1] - (floor_y + m.size_m[1] / 2)));
      bool near_vertex = false;
      for (double v : vertex_times) near_vertex = near_vertex || std::fabs(t - v) < 1e-4;
      if (!near_vertex) g.heading_rad = std::max(g.heading_rad, angleGap(std::atan2(-h[2], h[0]), p.heading_rad));
    }
  }
  return g;
}

/// Times from before the start to `rounds` cycles after it, off the vertices, plus the vertices
/// and the ends exactly.
std::vector<double> sampleTimes(const MoverSpec& m, double rounds) {
  std::vector<double> times;
  const double cycle = moverCycle_s(m);
  for (int i = 0; i < 3000; ++i) times.push_back(m.start_s - 2 + (rounds * cycle + 4) * i / 2999.0 + 1e-3 * std::sin(i));
  times.push_back(m.start_s);
  times.push_back(m.start_s + cycle);
  times.push_back(m.start_s + 2 * cycle);
  return times;
}

TEST(Movers, InTheSceneTheyMoveWhereTheClosedFormSays) {
  // A cylinder once along a short path (coordinates under 8 m), a box looping a 10 m square.
  MoverSpec cyl = mover({{1.5, -2.25}, {6.0, 1.0}, {3.3, 7.1}, {-1.7, 5.5}}, 1.3, false, 2.5);
  cyl.label = "cart", cyl.shape = MoverSpec::Shape::Cylinder, cyl.size_m[0] = 0.4, cyl.size_m[1] = 1.6, cyl.size_m[2] = 0;
  cyl.colour[0] = 0.2, cyl.colour[1] = 0.4, cyl.colour[2] = 0.6;
  MoverSpec box = mover({{-2.5, -2.5}, {2.5, -2.5}, {2.5, 2.5}, {-2.5, 2.5}}, 0.7, true, -3);
  box.label = "AGV_1";
  const std::vector<MoverSpec> movers = {cyl, box};
  Scene s = oneBoxScene();
  const double floor_y = -0.35;
  addMoversToScene(movers, floor_y, s);
  ASSERT_EQ(s.objects.size(), 3u);
  EXPECT_EQ(s.objects[1].name, "cart");
  EXPECT_EQ(s.objects[2].name, "AGV_1");
  ASSERT_EQ(s.materials.size(), 3u);
  EXPECT_FLOAT_EQ(s.materials[1].diffuse.y, 0.4f);
  EXPECT_EQ(s.triangleCount(), 1 + moverTriangles(cyl) + moverTriangles(box));
  EXPECT_EQ(s.positions.size(), 9 * s.triangleCount());
  EXPECT_EQ(s.normals.size(), 9 * s.triangleCount());
  EXPECT_TRUE(s.one_sided.empty()) << "the model's triangles are two-sided: so are the movers'";
  EXPECT_EQ(s.animation.object_node, (std::vector<int>{-1, 0, 1}));
  EXPECT_TRUE(animationProblems(s.animation, s.objects.size(), s.materials.size()).empty());
  for (std::size_t t = 1; t < s.triangleCount(); ++t) EXPECT_EQ(s.material_ids[t], s.object_ids[t]);
  // At rest: at the first point, standing on the floor.
  const RestShape rest = restShape(s, 1);
  EXPECT_EQ(rest.triangles, moverTriangles(cyl));
  EXPECT_NEAR(rest.centre[0], 1.5, 1e-6);
  EXPECT_NEAR(rest.centre[1], floor_y + 0.8, 1e-6);
  EXPECT_NEAR(rest.centre[2], -2.25, 1e-6);

  const Gaps cg = gapsOver(s, {cyl}, 1, floor_y, sampleTimes(cyl, 1.5));
  const Gaps bg = gapsOver(s, {box}, 2, floor_y, sampleTimes(box, 3));
  std::printf("gaps: cylinder %.3g m %.3g rad, box %.3g m %.3g rad\n", cg.position_m, cg.heading_rad, bg.position_m,
              bg.heading_rad);
  EXPECT_LT(cg.position_m, 1e-6);
  EXPECT_LT(bg.position_m, 1e-6);
  EXPECT_LT(cg.heading_rad, 1e-6);
  EXPECT_LT(bg.heading_rad, 1e-6);
  EXPECT_LT(cg.height_m, 1e-6);
  EXPECT_LT(bg.height_m, 1e-6);
}

TEST(Movers, InTheSceneALoopFacesAlongItsFirstSegmentAtTheEndOfEveryRound) {
  // A 20 m square at 0.5 m/s from 0: a round is 40 s exactly, so the clock's fraction is 1 at
  // 40 s, 80 s (the end of a cycle), where moverPose is back at the first vertex, facing along.
  const MoverSpec m = mover({{0, 0}, {5, 0}, {5, 5}, {0, 5}}, 0.5, true, 0);
  Scene s = oneBoxScene();
  addMoversToScene({m}, 0, s);
  AnimPose pose;
  for (double t : {0.0, 40.0, 80.0}) {
    SCOPED_TRACE("t = " + std::to_string(t));
    evaluateAt(s.animation, t, pose);
    const Mat4d& d = pose.node_delta[0];
    const double dir[3] = {1, 0, 0};  // at rest it faces +x, along the first segment
    double h[3];
    apply(d, dir, 0, h);
    EXPECT_LT(angleGap(std::atan2(-h[2], h[0]), moverPose(m, t).heading_rad), 1e-6);
    EXPECT_LT(angleGap(moverPose(m, t).heading_rad, 0), 1e-12);
  }
}

TEST(Movers, ALongLoopStaysWithinTheFloatBoundTheHeaderStates) {
  // The tour README's AGV: an 86 m loop 40 m wide. The curves' keys and values are floats: the
  // header's bound is 6e-8 x (length + extent) = 7.6e-6 m.
  MoverSpec agv = mover({{-20, 3}, {20, 3}, {20, 6}, {-20, 6}}, 1.0, true, 5);
  Scene s = oneBoxScene();
  addMoversToScene({agv}, 0, s);
  EXPECT_TRUE(animationProblems(s.animation, s.objects.size(), s.materials.size()).empty());
  const Gaps g = gapsOver(s, {agv}, 1, 0, sampleTimes(agv, 3));
  std::printf("gaps: 86 m loop %.3g m %.3g rad\n", g.position_m, g.heading_rad);
  EXPECT_LT(g.position_m, 6e-8 * (86 + 40));
  EXPECT_LT(g.heading_rad, 1e-6);
}

TEST(Movers, AModelsOwnAnimationKeepsWorkingWithMoversAdded) {
  Diagnostics diag;
  const std::optional<Scene> loaded = loadScene(test::sourcePath("tests/data/scene/anim/arm.wrl"), {}, diag);
  ASSERT_TRUE(loaded) << (diag.firstError() ? diag.firstError()->message : "");
  const Scene& model = *loaded;
  ASSERT_FALSE(model.animation.empty());
  Scene s = model;
  MoverSpec agv = mover({{-4, -4}, {4, -4}, {4, 4}}, 1.1, true, 0.5);
  agv.label = "AGV_1";
  addMoversToScene({agv}, 0.05, s);
  ASSERT_EQ(s.objects.size(), model.objects.size() + 1);
  EXPECT_TRUE(animationProblems(s.animation, s.objects.size(), s.materials.size()).empty());
  ASSERT_EQ(s.animation.object_node.size(), s.objects.size());
  // The model's objects keep their nodes (or none, when the model's object_node was empty).
  for (std::size_t o = 0; o < model.objects.size(); ++o)
    EXPECT_EQ(s.animation.object_node[o], model.animation.object_node.empty() ? -1 : model.animation.object_node[o]);
  AnimPose before, after;
  std::vector<Material> mat_before, mat_after;
  for (double t : {0.0, 1.0, 2.7, 5.0, 13.3, 40.0}) {
    SCOPED_TRACE("t = " + std::to_string(t));
    evaluateAt(model.animation, t, before);
    evaluateAt(s.animation, t, after);
    for (std::size_t n = 0; n < model.animation.nodes.size(); ++n)
      for (int k = 0; k < 16; ++k) EXPECT_EQ(before.node_delta[n].m[k], after.node_delta[n].m[k]) << "node " << n;
    materialsAt(model.animation, before, model.materials, mat_before);
    materialsAt(s.animation, after, s.materials, mat_after);
    for (std::size_t i = 0; i < model.materials.size(); ++i) {
      EXPECT_EQ(mat_before[i].diffuse.x, mat_after[i].diffuse.x);
      EXPECT_EQ(mat_before[i].transparency, mat_after[i].transparency);
    }
  }
  const Gaps g = gapsOver(s, {agv}, static_cast<std::uint32_t>(model.objects.size()), 0.05, sampleTimes(agv, 2));
  EXPECT_LT(g.position_m, 1e-6);
  EXPECT_LT(g.heading_rad, 1e-6);
}

TEST(Movers, TheFootprintDistanceIsTheBoxsRectangleOrTheCylindersDisk) {
  // A 1.2 x 0.8 box going -z (map heading +90 deg): its length lies along z, its width along x.
  MoverSpec box = mover({{0, 0}, {0, -10}}, 1.0, false, 0);
  EXPECT_NEAR(moverPose(box, 0).heading_rad, kPi / 2, 1e-12);
  EXPECT_NEAR(moverFootprintDistance(box, 0, 0.4, 0), 0.0, 1e-12) << "on the side face (x = width / 2)";
  EXPECT_NEAR(moverFootprintDistance(box, 0, 0.5, 0), 0.1, 1e-12);
  EXPECT_NEAR(moverFootprintDistance(box, 0, 0, 0.9), 0.3, 1e-12) << "past the end (z = length / 2)";
  EXPECT_NEAR(moverFootprintDistance(box, 0, 0.7, 0.9), std::hypot(0.3, 0.3), 1e-12) << "off a corner";
  EXPECT_EQ(moverFootprintDistance(box, 0, 0.1, -0.2), 0.0) << "inside";
  // Three seconds later it is 3 m further along -z.
  EXPECT_NEAR(moverFootprintDistance(box, 3, 0.5, -3), 0.1, 1e-12);
  MoverSpec cyl = box;
  cyl.shape = MoverSpec::Shape::Cylinder, cyl.size_m[0] = 0.5, cyl.size_m[1] = 1, cyl.size_m[2] = 0;
  EXPECT_NEAR(moverFootprintDistance(cyl, 0, 3, 4), 4.5, 1e-12);
  EXPECT_EQ(moverFootprintDistance(cyl, 0, 0.3, 0), 0.0);
}

TEST(Movers, TheClosestApproachIsFoundBetweenTheBodysPointsAndNotOnlyAtThem) {
  // A cylinder of radius 0.5 crosses x = 0 going +x at 1 m/s, at z = 0 from t = 0 (x = -5);
  // a body of radius 0.3 walks down x = 0 from z = 5 at t = 0 to z = -5 at t = 10, with only
  // its two end points given: their centres are sqrt(2) |t - 5| apart, so the body's centre is
  // on the mover's disk for |t - 5| <= 0.5 / sqrt(2), the first time at 4.646 s: the footprint
  // distance 0 there, the clearance minus the body's radius.
  MoverSpec m = mover({{-5, 0}, {5, 0}}, 1.0, false, 0);
  m.shape = MoverSpec::Shape::Cylinder, m.size_m[0] = 0.5, m.size_m[2] = 0;
  const std::vector<TimedPoint> path{{0, 0, 5}, {10, 0, -5}};
  const MoverApproach a = closestApproach(m, path, 0.3);
  ASSERT_TRUE(a.any);
  EXPECT_DOUBLE_EQ(a.clearance_m, -0.3);
  EXPECT_NEAR(a.t_s, 5 - 0.5 / std::sqrt(2.0), 0.02);
  EXPECT_LE(a.within_m, 0.02 + 1e-12);
  // The end points alone are 5 m apart from the mover (clearance 4.2 m each): a check only at
  // the points would miss the overlap.
  EXPECT_GT(moverFootprintDistance(m, 0, 0, 5) - 0.3, 4);
  EXPECT_GT(moverFootprintDistance(m, 10, 0, -5) - 0.3, 4);
  // The same crossing a second later: the body is 1 m past when the mover arrives; the closest
  // is where the distance between a point at (0, 5 - t) and one at (t - 6, 0) is least
  // (t = 5.5: sqrt(0.5^2 + 0.5^2)), less both radii.
  m.start_s = 1;
  const MoverApproach late = closestApproach(m, path, 0.3);
  EXPECT_NEAR(late.clearance_m, std::sqrt(0.5) - 0.8, late.within_m + 1e-9);
  EXPECT_NEAR(late.t_s, 5.5, 0.05);
  EXPECT_FALSE(closestApproach(m, {}, 0.3).any);
}

TEST(Movers, AVeryLongPathGetsACoarserStepThatIsSaid) {
  MoverSpec m = mover({{-5, 0}, {5, 0}}, 1.0, true, 0);
  std::vector<TimedPoint> path;
  for (int k = 0; k <= 100000; ++k) path.push_back({k * 1.0, 50.0 + std::sin(k * 0.1), 50.0});  // a day's walk
  const MoverApproach a = closestApproach(m, path, 0.3);
  EXPECT_GT(a.within_m, 0.02) << "over kMaxApproachChecks checks at 1 cm: coarser";
  EXPECT_LT(a.within_m, 1.0);
}

TEST(Movers, WhatTheyAddIsEstimatedAndBounded) {
  MoverSpec box = mover({{0, 0}, {3, 0}, {3, 2}, {0, 2}, {0, 1}}, 1, true, 0);
  MoverSpec cyl = mover({{0, 0}, {0, 9}}, 1, false, 0);
  cyl.label = "c", cyl.shape = MoverSpec::Shape::Cylinder, cyl.size_m[2] = 0;
  for (bool uvs : {false, true}) {
    Scene s = oneBoxScene();
    s.has_uvs = uvs;
    if (uvs) s.uvs.assign(6, 0.0f);
    const Scene before = s;
    addMoversToScene({box, cyl}, 0, s);
    const AnimationSet &a = s.animation, &b = before.animation;
    const std::size_t added = (s.positions.size() - before.positions.size() + s.normals.size() - before.normals.size() +
                               s.uvs.size() - before.uvs.size() + a.keys.size() - b.keys.size() + a.values.size() -
                               b.values.size()) * sizeof(float) +
                              (s.object_ids.size() - before.object_ids.size() + s.material_ids.size() - before.material_ids.size()) *
                                  sizeof(std::uint32_t) +
                              (s.one_sided.size() - before.one_sided.size()) +
                              (a.clocks.size() - b.clocks.size()) * sizeof(AnimClock) +
                              (a.curves.size() - b.curves.size()) * sizeof(AnimCurve) +
                              (a.routes.size() - b.routes.size()) * sizeof(AnimRoute) +
                              (a.nodes.size() - b.nodes.size()) * sizeof(AnimNode) +
                              (a.object_node.size() - b.object_node.size()) * sizeof(int) +
                              (s.materials.size() - before.materials.size()) * sizeof(Material) +
                              (s.objects.size() - before.objects.size()) * sizeof(SceneObject);
    const std::size_t estimate = moverSceneBytes({box, cyl}, uvs);
    EXPECT_LE(added, estimate);
    EXPECT_GE(added, estimate * 9 / 10) << "an estimate near what it is";
    EXPECT_EQ(s.uvs.size(), uvs ? 6 * s.triangleCount() : 0u);
    EXPECT_LE(s.positions.capacity(), s.positions.size()) << "grown once, not doubled";
  }
  // The bound: kMaxMovers cylinders with kMaxMoverPathPoints points in all.
  std::vector<MoverSpec> most(kMaxMovers, cyl);
  most[0].path_xz_m.clear();
  for (std::size_t i = 0; i < kMaxMoverPathPoints - 2 * (kMaxMovers - 1); ++i) most[0].path_xz_m.push_back({0.1 * (i % 2), 0.05 * i});
  const std::size_t bytes = moverSceneBytes(most, true);
  std::printf("the most movers add %zu bytes\n", bytes);
  EXPECT_LT(bytes, std::size_t{1300000});
}

}  // namespace
}  // namespace tourgen
