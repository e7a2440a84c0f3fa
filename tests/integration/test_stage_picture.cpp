// The stage picture against a real X server (Xvfb, Mesa's llvmpipe): the default character has a
// body and covers its bones through a dance; a test avatar written here with tinygltf (a VRM 1.0 in an
// A-pose, a VRM 0.x facing -Z) is retargeted, not just drawn in its rest; bad avatars are clear errors.
#include <gtest/gtest.h>

#include <stb/stb_image.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "rt/motion/bvh_writer.hpp"
#include "rt/motion/humanoid.hpp"
#include "test_support.hpp"
#include "xvfb.hpp"

namespace d2m {
namespace {

namespace fs = std::filesystem;

struct Frame {
  int w = 0, h = 0;
  std::vector<unsigned char> rgba;
  bool body(int x, int y) const {  // opaque: the figure (the shadow is partial alpha)
    return x >= 0 && y >= 0 && x < w && y < h && rgba[(static_cast<size_t>(y) * w + x) * 4 + 3] == 255;
  }
};

Frame load_rgba(const fs::path& p) {
  Frame f;
  int n = 0;
  unsigned char* d = stbi_load(p.string().c_str(), &f.w, &f.h, &n, 4);
  if (d) f.rgba.assign(d, d + static_cast<size_t>(f.w) * f.h * 4), stbi_image_free(d);
  return f;
}

// The figure's width across its chest-to-belly band (25-45 % down from its top), as a fraction of its
// height: per row of the band the longest run of body pixels (the trunk, and an arm only where it
// lies against it), the median over the rows. -1 when there is no figure.
double band_width(const Frame& f) {
  int top = -1, bottom = -1;
  for (int y = 0; y < f.h; ++y)
    for (int x = 0; x < f.w; ++x)
      if (f.body(x, y)) {
        if (top < 0) top = y;
        bottom = y;
        break;
      }
  if (top < 0 || bottom - top < 20) return -1;
  const double height = bottom - top + 1;
  const int y0 = top + static_cast<int>(0.25 * height), y1 = top + static_cast<int>(0.45 * height);
  std::vector<int> runs;
  for (int y = y0; y <= y1; ++y) {
    int best = 0, run = 0;
    for (int x = 0; x < f.w; ++x) run = f.body(x, y) ? run + 1 : 0, best = std::max(best, run);
    runs.push_back(best);
  }
  std::sort(runs.begin(), runs.end());
  return runs[runs.size() / 2] / height;
}

double median(std::vector<double> v) {
  if (v.empty()) return -1;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// --track's CSV: frame -> joint -> (x, y).
std::map<int, std::map<std::string, std::pair<double, double>>> read_track(const fs::path& p) {
  std::map<int, std::map<std::string, std::pair<double, double>>> out;
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string frame, t, joint, x, y;
    std::getline(ss, frame, ','), std::getline(ss, t, ','), std::getline(ss, joint, ','), std::getline(ss, x, ','), std::getline(ss, y, ',');
    out[std::stoi(frame)][joint] = {std::stod(x), std::stod(y)};
  }
  return out;
}

struct Coverage {
  int frames = 0, all_inside = 0;
  std::string worst;  // the joint most often outside
};

// In how many frames every tracked joint lies on the figure (its pixel or a neighbour: the joint sits
// inside the body, the outline is antialiased).
Coverage joint_coverage(const fs::path& frames, const fs::path& track) {
  Coverage c;
  std::map<std::string, int> outside;
  for (const auto& [i, joints] : read_track(track)) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06d.png", i);
    const Frame f = load_rgba(frames / name);
    if (f.w == 0) continue;
    ++c.frames;
    bool all = true;
    for (const auto& [joint, xy] : joints) {
      const int x = static_cast<int>(std::lround(xy.first)), y = static_cast<int>(std::lround(xy.second));
      bool in = false;
      for (int dy = -1; dy <= 1 && !in; ++dy)
        for (int dx = -1; dx <= 1 && !in; ++dx) in = f.body(x + dx, y + dy);
      if (!in) all = false, ++outside[joint];
    }
    c.all_inside += all;
  }
  int most = 0;
  for (const auto& [j, n] : outside)
    if (n > most) most = n, c.worst = j + " (" + std::to_string(n) + " frames)";
  return c;
}

// A small avatar: a box along every humanoid bone, each skinned rigidly to its bone, on nodes named
// J0, J1, ... (so only the VRM bone map says which is which). `a_pose`: the arms rest 40 degrees
// down, by rotations on the upper arms; `vrm0`: VRM 0.x's bone list, and the model facing -Z as
// VRM 0.x models do; `humanoid`: false writes no VRM extension at all (no humanoid bones).
void write_test_avatar(const fs::path& path, bool a_pose, bool vrm0, bool humanoid = true) {
  const Skeleton ref = reference_humanoid(0.85);  // smaller than the default character
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "d2m tests";
  const double turn = vrm0 ? M_PI : 0.0;  // VRM 0.x: the model faces -Z
  const Eigen::Quaterniond facing(Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitY()));
  std::vector<Eigen::Quaterniond> local(kHumanBones, Eigen::Quaterniond::Identity());
  if (a_pose) {
    local[index_of(HumanBone::LeftUpperArm)] = Eigen::AngleAxisd(-40 * M_PI / 180, Eigen::Vector3d::UnitZ());
    local[index_of(HumanBone::RightUpperArm)] = Eigen::AngleAxisd(40 * M_PI / 180, Eigen::Vector3d::UnitZ());
  }
  std::vector<Eigen::Matrix4d> world(kHumanBones);
  for (int b = 0; b < kHumanBones; ++b) {
    const Joint& j = ref.joints[static_cast<size_t>(b)];
    tinygltf::Node n;
    n.name = "J" + std::to_string(b);
    Eigen::Vector3d t = j.offset;
    Eigen::Quaterniond r = local[static_cast<size_t>(b)];
    if (j.parent < 0) t = facing * t, r = facing * r;
    n.translation = {t.x(), t.y(), t.z()};
    if (!r.isApprox(Eigen::Quaterniond::Identity())) n.rotation = {r.x(), r.y(), r.z(), r.w()};
    for (int c = 0; c < kHumanBones; ++c)
      if (ref.joints[static_cast<size_t>(c)].parent == b) n.children.push_back(c);
    Eigen::Matrix4d l = Eigen::Matrix4d::Identity();
    l.block<3, 3>(0, 0) = r.toRotationMatrix();
    l.block<3, 1>(0, 3) = t;
    world[static_cast<size_t>(b)] = j.parent < 0 ? l : Eigen::Matrix4d(world[static_cast<size_t>(j.parent)] * l);
    m.nodes.push_back(n);
  }
  // Boxes: from each bone's joint to the next one down its chain (its end site for the leaves), in
  // the bone's own frame, then into the bind pose.
  std::vector<float> pos;
  std::vector<std::uint8_t> joints;
  std::vector<float> weights;
  std::vector<std::uint16_t> idx;
  for (int b = 0; b < kHumanBones; ++b) {
    const Joint& j = ref.joints[static_cast<size_t>(b)];
    Eigen::Vector3d to = Eigen::Vector3d::Zero();
    for (int c = 0; c < kHumanBones; ++c)
      if (ref.joints[static_cast<size_t>(c)].parent == b && human_bone_chain_next(b) == c) to = ref.joints[static_cast<size_t>(c)].offset;
    if (j.has_end_site) to = j.end_site;
    if (to.norm() < 1e-6) continue;
    const bool trunk = b <= index_of(HumanBone::UpperChest);
    const double half = trunk ? 0.12 : b == index_of(HumanBone::Head) ? 0.09 : 0.045;
    const Eigen::Vector3d d = to.normalized();
    const Eigen::Vector3d side = std::abs(d.y()) > 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = d.cross(side).normalized(), v = d.cross(u);
    const auto base = static_cast<std::uint16_t>(pos.size() / 3);
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3d along = (k & 1) ? Eigen::Vector3d(to + d * half * 0.5) : Eigen::Vector3d(-d * half * 0.5);
      const Eigen::Vector3d p = along + ((k & 2) ? half : -half) * u + ((k & 4) ? half : -half) * v;
      const Eigen::Vector4d w = world[static_cast<size_t>(b)] * p.homogeneous();
      pos.insert(pos.end(), {static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z())});
      joints.insert(joints.end(), {static_cast<std::uint8_t>(b), 0, 0, 0});
      weights.insert(weights.end(), {1.0f, 0.0f, 0.0f, 0.0f});
    }
    static const int faces[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
    for (const auto& f : faces)
      for (int k : {0, 1, 2, 0, 2, 3}) idx.push_back(static_cast<std::uint16_t>(base + f[k]));
  }
  tinygltf::Buffer buf;
  auto view = [&](const void* data, size_t bytes, int target) {
    while (buf.data.size() % 4) buf.data.push_back(0);
    tinygltf::BufferView bv;
    bv.buffer = 0, bv.byteOffset = buf.data.size(), bv.byteLength = bytes, bv.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.data.insert(buf.data.end(), p, p + bytes);
    m.bufferViews.push_back(bv);
    return static_cast<int>(m.bufferViews.size() - 1);
  };
  auto accessor = [&](int view_index, int component, size_t count, int type) {
    tinygltf::Accessor a;
    a.bufferView = view_index, a.componentType = component, a.count = count, a.type = type;
    m.accessors.push_back(a);
    return static_cast<int>(m.accessors.size() - 1);
  };
  std::vector<float> ibm;
  for (int b = 0; b < kHumanBones; ++b) {
    const Eigen::Matrix4d inv = world[static_cast<size_t>(b)].inverse();
    for (int e = 0; e < 16; ++e) ibm.push_back(static_cast<float>(inv(e % 4, e / 4)));
  }
  const size_t nv = pos.size() / 3;
  tinygltf::Primitive pr;
  pr.attributes["POSITION"] = accessor(view(pos.data(), pos.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC3);
  float lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (size_t i = 0; i < pos.size(); ++i) lo[i % 3] = std::min(lo[i % 3], pos[i]), hi[i % 3] = std::max(hi[i % 3], pos[i]);
  m.accessors.back().minValues = {lo[0], lo[1], lo[2]};
  m.accessors.back().maxValues = {hi[0], hi[1], hi[2]};
  pr.attributes["JOINTS_0"] = accessor(view(joints.data(), joints.size(), TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE, nv, TINYGLTF_TYPE_VEC4);
  pr.attributes["WEIGHTS_0"] = accessor(view(weights.data(), weights.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_FLOAT, nv, TINYGLTF_TYPE_VEC4);
  pr.indices = accessor(view(idx.data(), idx.size() * 2, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT, idx.size(), TINYGLTF_TYPE_SCALAR);
  pr.mode = TINYGLTF_MODE_TRIANGLES;
  pr.material = 0;
  const int ibm_acc = accessor(view(ibm.data(), ibm.size() * 4, -1), TINYGLTF_COMPONENT_TYPE_FLOAT, kHumanBones, TINYGLTF_TYPE_MAT4);
  m.buffers.push_back(buf);
  tinygltf::Material mat;
  mat.pbrMetallicRoughness.baseColorFactor = {0.3, 0.8, 0.5, 1.0};
  m.materials.push_back(mat);
  tinygltf::Mesh mesh;
  mesh.primitives.push_back(pr);
  m.meshes.push_back(mesh);
  tinygltf::Skin skin;
  for (int b = 0; b < kHumanBones; ++b) skin.joints.push_back(b);
  skin.inverseBindMatrices = ibm_acc;
  m.skins.push_back(skin);
  tinygltf::Node mn;
  mn.name = "Body";
  mn.mesh = 0, mn.skin = 0;
  m.nodes.push_back(mn);
  tinygltf::Scene scene;
  scene.nodes = {0, kHumanBones};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  if (humanoid) {
    auto vrm_name = [](int b) {
      std::string n = human_bone_name(static_cast<HumanBone>(b));
      n[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(n[0])));
      return n;
    };
    tinygltf::Value::Object ext, hum;
    if (vrm0) {
      tinygltf::Value::Array bones;
      for (int b = 0; b < kHumanBones; ++b)
        bones.push_back(tinygltf::Value(tinygltf::Value::Object{{"bone", tinygltf::Value(vrm_name(b))}, {"node", tinygltf::Value(b)}}));
      hum["humanBones"] = tinygltf::Value(bones);
      ext["specVersion"] = tinygltf::Value(std::string("0.0"));
      ext["humanoid"] = tinygltf::Value(hum);
      m.extensions["VRM"] = tinygltf::Value(ext);
      m.extensionsUsed.push_back("VRM");
    } else {
      tinygltf::Value::Object bones;
      for (int b = 0; b < kHumanBones; ++b) bones[vrm_name(b)] = tinygltf::Value(tinygltf::Value::Object{{"node", tinygltf::Value(b)}});
      hum["humanBones"] = tinygltf::Value(bones);
      ext["specVersion"] = tinygltf::Value(std::string("1.0"));
      ext["humanoid"] = tinygltf::Value(hum);
      m.extensions["VRMC_vrm"] = tinygltf::Value(ext);
      m.extensionsUsed.push_back("VRMC_vrm");
    }
  }
  tinygltf::TinyGLTF writer;
  ASSERT_TRUE(writer.WriteGltfSceneToFile(&m, path.string(), true, true, false, true)) << "cannot write " << path;
}

// The canonical humanoid standing in its T-pose (every local rotation identity), `frames` at 30 fps.
void write_tpose_bvh(const fs::path& path, int frames = 2) {
  MotionClip clip;
  clip.name = "tpose";
  clip.skeleton = reference_humanoid(0.93);
  clip.frame_time = 1.0 / 30;
  clip.frames = frames;
  clip.values.assign(static_cast<size_t>(clip.frames * clip.skeleton.channel_count), 0.0);
  for (int f = 0; f < frames; ++f) clip.frame(f)[1] = 0.93;  // the root's Yposition
  write_bvh_file(path.string(), clip);
}

class StagePicture : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = test::temp_dir("stage");
    // A real dance: the demo song danced by the shipped CMU library, on the humanoid rig and on the
    // capture's own rig.
    ASSERT_EQ(test::run_d2m("demo-song -o " + (dir_ / "s.wav").string()).exit_code, 0);
    const auto r = test::run_d2m("dance " + (dir_ / "s.wav").string() + " -o " + (dir_ / "d.bvh").string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto rs = test::run_d2m("dance " + (dir_ / "s.wav").string() + " --rig source -o " + (dir_ / "src.bvh").string());
    ASSERT_EQ(rs.exit_code, 0) << rs.output;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  void SetUp() override {
    xvfb_ = std::make_unique<test::Xvfb>(dir_);
    ASSERT_TRUE(xvfb_->ok()) << "Xvfb did not start: " << test::read_text(dir_ / "xvfb.log");
  }
  void TearDown() override { xvfb_.reset(); }
  // Transparent stage frames of the dance, every 0.5 s over 30 s, with the joints tracked.
  test::RunResult frames(const std::string& name, const std::string& options, const std::string& bvh = "d.bvh", int seconds = 30) {
    fs::remove_all(dir_ / name);
    return test::run_d2m("view " + (dir_ / bvh).string() + " --frames " + (dir_ / name).string() + " --fps 2 --duration " + std::to_string(seconds) +
                         " --width 640 --height 360" +
                         " --background transparent --look stage --track " + (dir_ / (name + ".csv")).string() + " " + options);
  }
  std::vector<double> widths(const std::string& name) {
    std::vector<double> w;
    for (int i = 0;; ++i) {
      char file[64];
      std::snprintf(file, sizeof file, "frame_%06d.png", i);
      if (!fs::exists(dir_ / name / file)) break;
      if (const double b = band_width(load_rgba(dir_ / name / file)); b >= 0) w.push_back(b);
    }
    return w;
  }
  static fs::path dir_;
  std::unique_ptr<test::Xvfb> xvfb_;
};
fs::path StagePicture::dir_;

TEST_F(StagePicture, TheDefaultCharacterHasABodyAndCoversItsBones) {
  auto r = frames("mannequin", "");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = frames("sticks", "--avatar sticks");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<double> body = widths("mannequin"), sticks = widths("sticks");
  ASSERT_GE(body.size(), 50u);
  ASSERT_GE(sticks.size(), 50u);
  const double body_w = median(body), sticks_w = median(sticks);
  std::cout << "[ body ] chest-to-belly width / height, median over " << body.size() << " frames: character " << body_w << ", bones " << sticks_w
            << "\n";
  EXPECT_GE(body_w, 0.09) << "a body, not a stick figure";
  EXPECT_LT(sticks_w, 0.06) << "the measure tells the bones from a body";
  const Coverage c = joint_coverage(dir_ / "mannequin", dir_ / "mannequin.csv");
  std::cout << "[ body ] every joint of the humanoid inside the character's silhouette in " << c.all_inside << " of " << c.frames
            << " frames; most often outside: " << (c.worst.empty() ? "none" : c.worst) << "\n";
  ASSERT_GE(c.frames, 50);
  EXPECT_GE(c.all_inside, 0.95 * c.frames);
  // The capture's own rig (CMU's) retargets onto the character as well.
  r = frames("source", "", "src.bvh");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Coverage cs = joint_coverage(dir_ / "source", dir_ / "source.csv");
  EXPECT_GE(cs.all_inside, 0.95 * cs.frames) << cs.worst;
  EXPECT_GE(median(widths("source")), 0.09);
}

TEST_F(StagePicture, ATestAvatarIsRetargetedFromItsOwnRestPose) {
  write_test_avatar(dir_ / "a.vrm", true, false);
  write_test_avatar(dir_ / "a0.vrm", true, true);
  for (const char* avatar : {"a.vrm", "a0.vrm"}) {
    const std::string name = std::string("avatar-") + avatar;
    const auto r = frames(name, "--avatar " + (dir_ / avatar).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const Coverage c = joint_coverage(dir_ / name, dir_ / (name + ".csv"));
    std::cout << "[ avatar ] " << avatar << ": every joint inside the silhouette in " << c.all_inside << " of " << c.frames << " frames\n";
    ASSERT_GE(c.frames, 50);
    EXPECT_GE(c.all_inside, 0.95 * c.frames) << avatar << ": " << c.worst;
  }
  // The humanoid's T-pose onto avatars resting in an A-pose, one facing -Z: arms out level, the left
  // hand on the screen's right (the camera looks at the dancer's front), as on the default character.
  write_tpose_bvh(dir_ / "t.bvh");
  for (const char* avatar : {"default", "a.vrm", "a0.vrm"}) {
    const std::string spec = std::string(avatar) == "default" ? "default" : (dir_ / avatar).string();
    const auto r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --frames " + (dir_ / "tp").string() + " --fps 30 --width 640 --height 360 --track " +
                                 (dir_ / "tp.csv").string() + " --avatar " + spec);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    auto joints = read_track(dir_ / "tp.csv")[0];
    const auto hips = joints["Hips"], lh = joints["LeftHand"], rh = joints["RightHand"], la = joints["LeftUpperArm"], ra = joints["RightUpperArm"];
    std::cout << "[ avatar ] " << avatar << " in the T-pose: left hand " << lh.first - hips.first << " px right of the hips, " << la.second - lh.second
              << " px above its shoulder\n";
    EXPECT_GT(lh.first, hips.first + 60) << avatar;
    EXPECT_LT(rh.first, hips.first - 60) << avatar;
    // Level arms: the hands as high as the shoulders (an A-pose left alone would have them far lower).
    const double arm = std::hypot(lh.first - la.first, lh.second - la.second);
    EXPECT_LT(std::abs(lh.second - la.second), 0.15 * arm) << avatar;
    EXPECT_LT(std::abs(rh.second - ra.second), 0.15 * arm) << avatar;
  }
}

TEST_F(StagePicture, BadAvatarsAreClearErrorsInUnderASecond) {
  test::write_text(dir_ / "t.bvh", "");
  write_tpose_bvh(dir_ / "t.bvh");
  test::write_text(dir_ / "text.vrm", "this is not an avatar\n");
  write_test_avatar(dir_ / "nobones.glb", false, false, false);
  {
    std::ofstream big(dir_ / "big.vrm", std::ios::binary);
    big << "glTF";
  }
  fs::resize_file(dir_ / "big.vrm", 500ull << 20);  // sparse: 500 MB that take no disk
  std::string glb = test::read_text(dir_ / "nobones.glb");
  write_test_avatar(dir_ / "ok.glb", false, false);
  const std::string ok = test::read_text(dir_ / "ok.glb");
  test::write_text(dir_ / "cut.glb", ok.substr(0, ok.size() / 2));
  const std::pair<const char*, const char*> cases[] = {
      {"text.vrm", "not a glTF"}, {"nobones.glb", "no humanoid bones"}, {"big.vrm", "too big"}, {"cut.glb", "cut.glb:"}, {"missing.vrm", "cannot read"}};
  for (const auto& [file, reason] : cases) {
    const auto t0 = std::chrono::steady_clock::now();
    const auto r = test::run_d2m("view " + (dir_ / "t.bvh").string() + " --screenshot " + (dir_ / "x.png").string() + " --avatar " + (dir_ / file).string());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.exit_code, 2) << file << ": " << r.output;
    EXPECT_NE(r.output.find(reason), std::string::npos) << file << ": " << r.output;
    EXPECT_LT(s, 1.0) << file;
    EXPECT_FALSE(fs::exists(dir_ / "x.png")) << file;
  }
}

// Keyed over video: premultiplied alpha (no colour brighter than its coverage), the body opaque, its
// shadow on the floor partly transparent, clear away from the dancer.
TEST_F(StagePicture, TransparentFramesArePremultipliedWithTheBodyAndItsShadow) {
  const auto r = frames("keyed", "", "d.bvh", 5);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  long body = 0, shadow = 0, over = 0, corner_opaque = 0;
  for (int i = 0; i < 10; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06d.png", i);
    const Frame f = load_rgba(dir_ / "keyed" / name);
    ASSERT_EQ(f.w, 640) << name;
    for (int y = 0; y < f.h; ++y)
      for (int x = 0; x < f.w; ++x) {
        const unsigned char* p = &f.rgba[(static_cast<size_t>(y) * f.w + x) * 4];
        body += p[3] == 255;
        shadow += p[3] > 10 && p[3] < 255;
        over += std::max({p[0], p[1], p[2]}) > p[3];
        if ((x < 20 || x >= f.w - 20) && y < 20) corner_opaque += p[3] != 0;
      }
  }
  std::cout << "[ keyed ] 10 frames: " << body << " body pixels, " << shadow << " shadow pixels, " << over << " brighter than their alpha\n";
  EXPECT_GT(body, 10 * 3000);
  EXPECT_GT(shadow, 10 * 300) << "the shadow is kept as partial alpha";
  EXPECT_EQ(over, 0) << "premultiplied";
  EXPECT_EQ(corner_opaque, 0);
}

// A troupe: five in formation take far more of the stage than one, and dance different poses unless
// in unison (then the lead's neighbours match it, mirrored or not).
TEST_F(StagePicture, ATroupeDancesInFormation) {
  auto extent = [&](const std::string& name) {
    const Frame f = load_rgba(dir_ / name / "frame_000004.png");
    int x0 = f.w, x1 = -1;
    std::vector<bool> column(static_cast<size_t>(f.w), false);
    for (int y = 0; y < f.h; ++y)
      for (int x = 0; x < f.w; ++x)
        if (f.body(x, y)) x0 = std::min(x0, x), x1 = std::max(x1, x), column[static_cast<size_t>(x)] = true;
    int groups = 0;  // runs of columns with body in them: figures side by side
    for (int x = 0; x < f.w; ++x) groups += column[static_cast<size_t>(x)] && (x == 0 || !column[static_cast<size_t>(x - 1)]);
    return std::make_pair(x1 - x0, groups);
  };
  for (const char* dancers : {"1", "5"}) {
    const auto r = frames(std::string("troupe") + dancers, std::string("--dancers ") + dancers, "d.bvh", 3);
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  const auto [w1, n1] = extent("troupe1");
  const auto [w5, n5] = extent("troupe5");
  std::cout << "[ troupe ] width " << w1 << " px and " << n1 << " figure(s) side by side for one dancer, " << w5 << " px and " << n5 << " for five\n";
  EXPECT_GT(w5, 2 * w1);
  EXPECT_EQ(n1, 1);
  EXPECT_GE(n5, 3);
  const auto bad = test::run_d2m("view " + (dir_ / "d.bvh").string() + " --screenshot " + (dir_ / "x.png").string() + " --dancers 9");
  EXPECT_NE(bad.exit_code, 0);
}

// The show moves with what is heard: over a song the camera drifts and cuts (a dancer standing still
// moves on the screen); over silence nothing at all changes from frame to frame.
TEST_F(StagePicture, TheShowMovesWithTheMusicAndStandsStillInSilence) {
  write_tpose_bvh(dir_ / "still.bvh", 30 * 24);
  {
    // 24 s of digital silence, 16-bit mono WAV.
    const int rate = 22050, n = rate * 24;
    std::ofstream w(dir_ / "silence.wav", std::ios::binary);
    auto u32 = [&](std::uint32_t v) { w.write(reinterpret_cast<const char*>(&v), 4); };
    auto u16 = [&](std::uint16_t v) { w.write(reinterpret_cast<const char*>(&v), 2); };
    w << "RIFF", u32(36 + 2 * n), w << "WAVEfmt ", u32(16), u16(1), u16(1), u32(rate), u32(2 * rate), u16(2), u16(16), w << "data", u32(2 * n);
    const std::vector<char> zeros(static_cast<size_t>(2 * n), 0);
    w.write(zeros.data(), static_cast<long>(zeros.size()));
  }
  auto run = [&](const std::string& name, const std::string& audio) {
    fs::remove_all(dir_ / name);
    const auto r = test::run_d2m("view " + (dir_ / "still.bvh").string() + " --audio " + (dir_ / audio).string() + " --frames " + (dir_ / name).string() +
                                 " --fps 2 --duration 22 --width 320 --height 180 --track " + (dir_ / (name + ".csv")).string());
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return read_track(dir_ / (name + ".csv"));
  };
  auto hand_travel = [](const std::map<int, std::map<std::string, std::pair<double, double>>>& t) {
    double most = 0;
    const auto first = t.at(0).at("LeftHand");
    for (const auto& [i, joints] : t) most = std::max(most, std::hypot(joints.at("LeftHand").first - first.first, joints.at("LeftHand").second - first.second));
    return most;
  };
  const auto song = run("show-song", "s.wav"), silence = run("show-silence", "silence.wav");
  ASSERT_GE(song.size(), 40u);
  ASSERT_GE(silence.size(), 40u);
  const double moved = hand_travel(song), still = hand_travel(silence);
  std::cout << "[ show ] a still dancer's hand travels " << moved << " px on the screen over the song, " << still << " px over silence\n";
  EXPECT_GT(moved, 20.0) << "the camera drifts and cuts with the music";
  EXPECT_LT(still, 0.5) << "silence: the camera stands still";
  // And the picture itself does not change in silence (no light pulse without a beat).
  const std::string a = test::read_text(dir_ / "show-silence" / "frame_000010.png"), b = test::read_text(dir_ / "show-silence" / "frame_000040.png");
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace d2m
