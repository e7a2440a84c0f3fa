// The live foot lock: a chain of built-in pieces joined through seams, played at 100 Hz as the live engine
// plays it, skates less with rt/motion/foot_planter than without, leaves lifted feet (steps) alone, keeps the
// feet's orientation and the legs' lengths, and a skeleton without legs is left alone.
#include <gtest/gtest.h>

#include <cstdio>

#include "builtin_db.hpp"
#include "rt/motion/foot_planter.hpp"
#include "rt/live/motion_sequencer.hpp"

namespace d2m {
namespace {

using test::builtin_db;

// Pieces of the built-in library, each entered through a transition to another clip where there is one
// (so that every join is a seam whose fading offset moves the body), played at natural speed.
std::vector<MotionPiece> seamed_chain(const MotionDatabase& db, double seconds) {
  std::vector<MotionPiece> out;
  int clip = static_cast<int>(db.clips.size()) - 1, key = 0;  // its feet lift off the floor
  double t = 0;
  while (t < seconds) {
    const DbClip& c = db.clips[static_cast<size_t>(clip)];
    MotionPiece p;
    p.clip = clip, p.from_key = key, p.to_key = key + 1;
    p.src0 = c.keyframes[static_cast<size_t>(key)] / c.fps, p.src1 = c.keyframes[static_cast<size_t>(key + 1)] / c.fps;
    p.t0 = t, p.t1 = t + (p.src1 - p.src0);
    p.seam = !out.empty() && out.back().clip != clip;
    out.push_back(p);
    t = p.t1;
    int next_clip = clip, next_key = key + 1;
    for (const Transition& tr : db.transitions)
      if (static_cast<int>(tr.from_clip) == clip && static_cast<int>(tr.from_key) == key + 1 && static_cast<int>(tr.to_clip) != clip &&
          tr.to_key + 1 < db.clips[tr.to_clip].keyframes.size()) {
        next_clip = static_cast<int>(tr.to_clip), next_key = static_cast<int>(tr.to_key);
        break;
      }
    if (static_cast<size_t>(next_key) + 1 >= db.clips[static_cast<size_t>(next_clip)].keyframes.size()) next_clip = (clip + 1) % static_cast<int>(db.clips.size()), next_key = 0;
    clip = next_clip, key = next_key;
  }
  return out;
}

struct Played {
  std::vector<std::vector<Eigen::Vector3d>> g;
  std::vector<std::vector<Eigen::Quaterniond>> r;
  int seams = 0;
  std::uint64_t pins = 0;
};

Played play(const MotionDatabase& db, bool lock) {
  MotionSequencer seq(db);
  FootPlanter feet(db);
  Played out;
  for (const MotionPiece& p : seamed_chain(db, 12.0)) {
    out.seams += p.seam;
    seq.append(p);
  }
  Pose pose;
  pose.resize(db.skeleton.joints.size());
  for (int i = 0; i < 1100; ++i) {
    const double t = i / 100.0;
    seq.sample(t, pose, nullptr);
    if (lock) feet.apply(t, seq.current_clip(), seq.current_src(), pose);
    out.g.emplace_back(), out.r.emplace_back();
    forward_kinematics(db.skeleton, pose, out.g.back(), out.r.back());
  }
  out.pins = feet.pins();
  return out;
}

// Mean horizontal speed (sizes/s) of the ankles while near their lowest point and not lifting: what a
// viewer sees as skating.
double skating(const MotionDatabase& db, const Played& p) {
  const double size = db.skeleton.rest_height();
  double sum = 0;
  long n = 0;
  for (const Leg& leg : find_legs(db.skeleton)) {
    const auto a = static_cast<size_t>(leg.ankle);
    double low = 1e300;
    for (const auto& f : p.g) low = std::min(low, f[a].y());
    for (size_t f = 1; f < p.g.size(); ++f) {
      const Eigen::Vector3d v = (p.g[f][a] - p.g[f - 1][a]) * 100.0 / size;
      if ((p.g[f][a].y() - low) / size < 0.03 && std::abs(v.y()) < 0.3) sum += std::hypot(v.x(), v.z()), ++n;
    }
  }
  return n ? sum / static_cast<double>(n) : 0.0;
}

TEST(FootPlanter, PlantedFeetSkateLessThroughSeams) {
  const MotionDatabase& db = builtin_db();
  ASSERT_EQ(find_legs(db.skeleton).size(), 2u);
  const Played free = play(db, false), held = play(db, true);
  ASSERT_GE(free.seams, 5);
  const double a = skating(db, free), b = skating(db, held);
  ASSERT_GT(a, 0.05) << "the seams do make planted feet slide";
  std::printf("[ feet ] skating %.3f sizes/s without the lock, %.3f with it, over %d seams\n", a, b, free.seams);
  EXPECT_LT(b, 0.5 * a) << a << " -> " << b;
  EXPECT_GE(held.pins, 2u) << "each foot is pinned";
  // Steps still step: while the free ankle is lifted (a step, not a slide along the floor), the held one
  // travels as far. (The built-in dancer's feet slide along the floor too, 0.18-0.37 sizes/s in its own
  // clips: those slides are what the lock holds.)
  double free_step = 0, held_step = 0;
  const double size = db.skeleton.rest_height();
  for (const Leg& leg : find_legs(db.skeleton)) {
    const auto an = static_cast<size_t>(leg.ankle);
    double low = 1e300;
    for (const auto& f : free.g) low = std::min(low, f[an].y());
    for (size_t f = 1; f < free.g.size(); ++f) {
      if ((free.g[f][an].y() - low) / size < 0.06) continue;
      free_step += (free.g[f][an] - free.g[f - 1][an]).norm() / size, held_step += (held.g[f][an] - held.g[f - 1][an]).norm() / size;
    }
  }
  std::printf("[ feet ] ankle travel while lifted: %.3f free, %.3f held (sizes)\n", free_step, held_step);
  ASSERT_GT(free_step, 0.0);
  EXPECT_GT(held_step, 0.8 * free_step);
  // The feet keep their world orientation and the legs their lengths: IK turns the hip and the knee only.
  double turn = 0, stretch = 0;
  for (const Leg& leg : find_legs(db.skeleton)) {
    const auto h = static_cast<size_t>(leg.hip), k = static_cast<size_t>(leg.knee), an = static_cast<size_t>(leg.ankle);
    for (size_t f = 0; f < free.g.size(); f += 5) {
      turn = std::max(turn, free.r[f][an].angularDistance(held.r[f][an]));
      auto len = [&](const Played& p) { return (p.g[f][k] - p.g[f][h]).norm() + (p.g[f][an] - p.g[f][k]).norm(); };
      stretch = std::max(stretch, std::abs(len(held) - len(free)));
    }
  }
  EXPECT_LT(turn, 1e-3);
  EXPECT_LT(stretch, 1e-6 * db.skeleton.rest_height() + 1e-4);
}

TEST(FootPlanter, ASkeletonWithoutLegsIsLeftAlone) {
  MotionDatabase db = builtin_db();
  for (Joint& j : db.skeleton.joints) j.name = "bone_" + std::to_string(&j - db.skeleton.joints.data());
  FootPlanter feet(db);
  EXPECT_EQ(feet.legs(), 0);
  Pose pose, before;
  pose.resize(db.skeleton.joints.size());
  db.pose(0, 10, pose);
  before = pose;
  feet.apply(0.1, 0, 10 / db.clips[0].fps, pose);
  for (size_t j = 0; j < pose.rotation.size(); ++j) EXPECT_TRUE(pose.rotation[j].isApprox(before.rotation[j])) << j;
}

}  // namespace
}  // namespace d2m
