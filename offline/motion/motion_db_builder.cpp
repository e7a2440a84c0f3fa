#include "motion_db_builder.hpp"
#include "rt/motion/rotation.hpp"

#include <algorithm>
#include <cmath>

#include "joint_weights.hpp"
#include "rt/motion/humanoid_clip.hpp"
#include "rt/motion/humanoid_retarget.hpp"
#include "rt/core/error.hpp"

namespace d2m {
namespace {

// Features of every frame of one clip: joint positions relative to the root and velocities, both
// rotated into the root's heading frame and divided by the skeleton's size.
std::vector<float> clip_features(const MotionClip& clip, double fps, const std::vector<std::int32_t>& joints,
                                 double size) {
  const int n = clip.frames;
  const size_t nf = joints.size();
  std::vector<std::vector<Eigen::Vector3d>> world(static_cast<size_t>(n));
  std::vector<Eigen::Quaterniond> heading_inv(static_cast<size_t>(n));
  std::vector<Eigen::Quaterniond> rot;
  Pose pose;
  for (int f = 0; f < n; ++f) {
    channels_to_pose(clip.skeleton, clip.frame(f), pose);
    forward_kinematics(clip.skeleton, pose, world[static_cast<size_t>(f)], rot);
    heading_inv[static_cast<size_t>(f)] = Eigen::Quaterniond(Eigen::AngleAxisd(-heading_of(rot[0]), Eigen::Vector3d::UnitY()));
  }
  std::vector<float> out(static_cast<size_t>(n) * nf * 6);
  for (int f = 0; f < n; ++f) {
    const int a = std::max(0, f - 1), b = std::min(n - 1, f + 1);
    const double dt = n > 1 ? (b - a) / fps : 1.0;
    const auto& p = world[static_cast<size_t>(f)];
    const auto& hi = heading_inv[static_cast<size_t>(f)];
    float* o = out.data() + static_cast<size_t>(f) * nf * 6;
    for (size_t k = 0; k < nf; ++k) {
      const auto j = static_cast<size_t>(joints[k]);
      const Eigen::Vector3d rel = hi * (p[j] - p[0]) / size;
      const Eigen::Vector3d vel = hi * (world[static_cast<size_t>(b)][j] - world[static_cast<size_t>(a)][j]) / (dt * size);
      for (int i = 0; i < 3; ++i) o[6 * k + i] = static_cast<float>(rel[i]), o[6 * k + 3 + i] = static_cast<float>(vel[i]);
    }
  }
  return out;
}

// Clips on different rigs are written onto one canonical humanoid, at the first clip's size, so that
// they make one library; that needs every rig to have the humanoid's required bones.
std::vector<ClipInput> on_one_rig(const std::vector<ClipInput>& inputs) {
  const std::string sig = inputs[0].clip.skeleton.signature();
  bool mixed = false;
  for (const auto& in : inputs) mixed |= in.clip.skeleton.signature() != sig;
  if (!mixed) return {};
  for (const auto& in : inputs)
    if (const std::string missing = HumanoidRetarget(in.clip.skeleton).missing_required(); !missing.empty())
      throw InputError("clips " + inputs[0].clip.name + " and " + in.clip.name + " are on different skeletons, which d2m retargets onto one humanoid, but " +
                       in.clip.name + " has no " + missing + " (by their names); build a separate library for each rig");
  const Skeleton rig = reference_humanoid(HumanoidRetarget(inputs[0].clip.skeleton, 0.0).hip_height());
  std::vector<ClipInput> out;
  for (const auto& in : inputs) out.push_back({humanoid_clip(in.clip, rig), in.style});
  return out;
}

}  // namespace

SeamCost seam_cost(const float* a, const float* b, size_t nf) {
  double dp = 0.0, dv = 0.0;
  for (size_t k = 0; k < nf; ++k) {
    for (int i = 0; i < 3; ++i) {
      const double p = a[6 * k + i] - b[6 * k + i];
      const double v = a[6 * k + 3 + i] - b[6 * k + 3 + i];
      dp += p * p;
      dv += v * v;
    }
  }
  const double n = nf ? static_cast<double>(nf) : 1.0;
  return {static_cast<float>(std::sqrt(dp / n)), static_cast<float>(std::sqrt(dv / n))};
}

MotionDatabase build_motion_db(const std::vector<ClipInput>& given, const BuildOptions& opt) {
  if (given.empty()) throw InputError("no clips to build a motion database from");
  const std::vector<ClipInput> retargeted = on_one_rig(given);
  const std::vector<ClipInput>& inputs = retargeted.empty() ? given : retargeted;
  MotionDatabase db;
  db.skeleton = inputs[0].clip.skeleton;
  const size_t nj = db.skeleton.joints.size();
  db.height = std::max(1e-6, db.skeleton.rest_height());
  db.thresholds = opt.thresholds;
  for (size_t j = 0; j < nj; ++j) {
    for (auto c : db.skeleton.joints[j].channels)
      if (!is_rotation(c)) {
        db.translating_joints.push_back(static_cast<std::int32_t>(j));
        break;
      }
  }

  // One set of weights for the whole library, from all clips' speeds together.
  std::vector<std::vector<float>> speeds;
  std::vector<float> all;
  int total = 0;
  for (const auto& in : inputs) {
    speeds.push_back(joint_angular_speeds(in.clip, in.clip.fps(), opt.analysis.max_joint_rad_s,
                                         opt.analysis.vector_smoothing_frames));
    all.insert(all.end(), speeds.back().begin(), speeds.back().end());
    total += in.clip.frames;
  }
  const auto weights = joint_weights(db.skeleton, all, total, opt.analysis.dead_joint_rad_s);
  all.clear();
  all.shrink_to_fit();
  for (size_t j = 0; j < nj; ++j) {
    db.joint_weights.push_back(static_cast<float>(weights[j]));
    if (weights[j] > 0.0 && j != 0) db.feature_joints.push_back(static_cast<std::int32_t>(j));
  }

  Pose pose;
  for (size_t ci = 0; ci < inputs.size(); ++ci) {
    const MotionClip& clip = inputs[ci].clip;
    const double fps = clip.fps();
    auto a = analyze_motion(std::move(speeds[ci]), weights, clip.frames, nj, fps, opt.analysis);
    DbClip c;
    c.name = clip.name;
    c.style = inputs[ci].style;
    c.fps = fps;
    c.frames = clip.frames;
    c.rotations.reserve(static_cast<size_t>(clip.frames) * nj * 4);
    c.translations.reserve(static_cast<size_t>(clip.frames) * db.translating_joints.size() * 3);
    for (int f = 0; f < clip.frames; ++f) {
      channels_to_pose(clip.skeleton, clip.frame(f), pose);
      for (size_t j = 0; j < nj; ++j) {
        const auto& q = pose.rotation[j];
        for (double v : {q.w(), q.x(), q.y(), q.z()}) c.rotations.push_back(static_cast<float>(v));
      }
      for (auto j : db.translating_joints)
        for (int i = 0; i < 3; ++i) c.translations.push_back(static_cast<float>(pose.translation[static_cast<size_t>(j)][i]));
    }
    for (double e : a.effort) c.effort.push_back(static_cast<float>(e));
    for (int k : a.keyframes) c.keyframes.push_back(k);
    for (double v : a.intensity) c.intensity.push_back(static_cast<float>(v));
    c.features = clip_features(clip, fps, db.feature_joints, db.height);
    db.clips.push_back(std::move(c));
  }

  // Transitions: from every keyframe to every other keyframe whose seam passes both thresholds, the
  // best few per source keyframe (continuing the same clip is always allowed and not stored).
  const size_t nf = db.feature_joints.size();
  const auto& th = db.thresholds;
  std::vector<Transition> row;
  for (std::uint32_t ca = 0; ca < db.clips.size(); ++ca) {
    for (std::uint32_t ka = 0; ka < db.clips[ca].keyframes.size(); ++ka) {
      row.clear();
      const float* fa = db.features(static_cast<int>(ca), db.clips[ca].keyframes[ka]);
      for (std::uint32_t cb = 0; cb < db.clips.size(); ++cb) {
        for (std::uint32_t kb = 0; kb < db.clips[cb].keyframes.size(); ++kb) {
          if (ca == cb && ka == kb) continue;
          const auto cost = seam_cost(fa, db.features(static_cast<int>(cb), db.clips[cb].keyframes[kb]), nf);
          if (cost.pose <= th.max_pose && cost.velocity <= th.max_velocity) row.push_back({ca, ka, cb, kb, cost.pose, cost.velocity});
        }
      }
      auto score = [&](const Transition& t) { return t.pose_cost / th.max_pose + t.velocity_cost / th.max_velocity; };
      if (row.size() > th.max_per_keyframe) {
        std::nth_element(row.begin(), row.begin() + th.max_per_keyframe, row.end(),
                         [&](const Transition& x, const Transition& y) { return score(x) < score(y); });
        row.resize(th.max_per_keyframe);
      }
      std::sort(row.begin(), row.end(), [&](const Transition& x, const Transition& y) { return score(x) < score(y); });
      db.transitions.insert(db.transitions.end(), row.begin(), row.end());
    }
  }
  return db;
}

}  // namespace d2m
