#include "character.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>

#include "rt/core/error.hpp"
#include "rt/core/executable_path.hpp"
#include "rt/motion/humanoid_map.hpp"
#include "rt/motion/humanoid_retarget.hpp"

namespace d2m::viewer {
namespace {

namespace fs = std::filesystem;
using tinygltf::Model;

constexpr std::uintmax_t kMaxFileBytes = 256ull << 20;  // VRM avatars are 5-100 MB; more is not an avatar
constexpr std::size_t kMaxVertices = 4u << 20;
constexpr int kSamples = 600;

// An accessor's elements as floats (normalised integers scaled to 0..1, plain integers as values),
// bounds-checked against its buffer: a damaged file is an error, never a read out of bounds.
std::vector<float> read_accessor(const Model& m, int index, int want_components, const std::string& what) {
  if (index < 0 || index >= static_cast<int>(m.accessors.size())) throw InputError(what + ": no such accessor");
  const tinygltf::Accessor& a = m.accessors[static_cast<size_t>(index)];
  const int nc = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  const int cs = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  if (nc != want_components || cs <= 0) throw InputError(what + ": unexpected accessor type");
  if (a.sparse.isSparse) throw InputError(what + ": sparse accessors are not supported");
  std::vector<float> out(a.count * static_cast<size_t>(nc), 0.0f);
  if (a.bufferView < 0) return out;
  if (a.bufferView >= static_cast<int>(m.bufferViews.size())) throw InputError(what + ": no such buffer view");
  const tinygltf::BufferView& v = m.bufferViews[static_cast<size_t>(a.bufferView)];
  if (v.buffer < 0 || v.buffer >= static_cast<int>(m.buffers.size())) throw InputError(what + ": no such buffer");
  const auto& data = m.buffers[static_cast<size_t>(v.buffer)].data;
  const size_t elem = static_cast<size_t>(nc) * static_cast<size_t>(cs);
  const size_t stride = v.byteStride ? v.byteStride : elem;
  if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset) throw InputError(what + ": buffer view outside its buffer");
  if (a.count && (a.byteOffset > v.byteLength || (a.count - 1) * stride + elem > v.byteLength - a.byteOffset))
    throw InputError(what + ": accessor outside its buffer view");
  const unsigned char* base = data.data() + v.byteOffset + a.byteOffset;
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < nc; ++c) {
      const unsigned char* p = base + i * stride + static_cast<size_t>(c * cs);
      float x = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&x, p, 4); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: x = a.normalized ? *p / 255.0f : *p; break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: x = a.normalized ? std::max(-1.0f, static_cast<int8_t>(*p) / 127.0f) : static_cast<int8_t>(*p); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t u;
          std::memcpy(&u, p, 2);
          x = a.normalized ? u / 65535.0f : u;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          int16_t u;
          std::memcpy(&u, p, 2);
          x = a.normalized ? std::max(-1.0f, u / 32767.0f) : u;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          uint32_t u;
          std::memcpy(&u, p, 4);
          x = static_cast<float>(u);
          break;
        }
        default: throw InputError(what + ": unsupported component type");
      }
      out[i * static_cast<size_t>(nc) + static_cast<size_t>(c)] = std::isfinite(x) ? x : 0.0f;
    }
  return out;
}

std::vector<std::uint32_t> read_indices(const Model& m, int index, const std::string& what) {
  const std::vector<float> f = read_accessor(m, index, 1, what);
  std::vector<std::uint32_t> out(f.size());
  // Floats hold every index exactly up to 2^24, more than kMaxVertices.
  for (size_t i = 0; i < f.size(); ++i) out[i] = static_cast<std::uint32_t>(std::max(0.0f, f[i]));
  return out;
}

std::string lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// VRM's lowerCamelCase bone names ("leftUpperArm") are Unity's with a small first letter.
int bone_from_vrm_name(std::string n) {
  if (n.empty()) return -1;
  n[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(n[0])));
  return human_bone_from_name(n.c_str());
}


Eigen::Matrix4d trs(const Eigen::Vector3d& t, const Eigen::Quaterniond& r, const Eigen::Vector3d& s) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = r.toRotationMatrix() * s.asDiagonal();
  m.block<3, 1>(0, 3) = t;
  return m;
}

}  // namespace

std::string CharacterModel::default_path() {
  std::error_code ec;
  for (const fs::path& p : {executable_path().parent_path() / "data" / "characters" / "mannequin.glb", fs::path(D2M_DEFAULT_CHARACTER)})
    if (fs::is_regular_file(p, ec)) return p.string();
  return D2M_DEFAULT_CHARACTER;
}

CharacterModel CharacterModel::load(const std::string& path) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot read it (" + ec.message() + ")");
  if (size > kMaxFileBytes)
    throw InputError(path + ": " + std::to_string(size >> 20) + " MB is too big for an avatar (at most " + std::to_string(kMaxFileBytes >> 20) + " MB)");
  char magic[4] = {};
  {
    std::ifstream f(path, std::ios::binary);
    f.read(magic, 4);
  }
  const bool binary = std::memcmp(magic, "glTF", 4) == 0;
  if (!binary && magic[0] != '{') throw InputError(path + ": not a glTF 2.0 or VRM file (neither a .glb/.vrm binary nor glTF JSON)");
  tinygltf::TinyGLTF loader;
  Model m;
  std::string err, warn;
  const bool ok = binary ? loader.LoadBinaryFromFile(&m, &err, &warn, path) : loader.LoadASCIIFromFile(&m, &err, &warn, path);
  if (!ok) throw InputError(path + ": not a readable glTF file: " + (err.empty() ? "unknown error" : err.substr(0, 300)));

  CharacterModel c;
  c.name = fs::path(path).stem().string();
  const size_t nn = m.nodes.size();
  c.nodes_.resize(nn);
  for (size_t i = 0; i < nn; ++i) {
    const tinygltf::Node& n = m.nodes[i];
    Node& d = c.nodes_[i];
    if (n.matrix.size() == 16) {
      Eigen::Matrix4d mm;
      for (int k = 0; k < 16; ++k) mm(k % 4, k / 4) = n.matrix[static_cast<size_t>(k)];
      d.t = mm.block<3, 1>(0, 3);
      Eigen::Matrix3d a = mm.block<3, 3>(0, 0);
      for (int k = 0; k < 3; ++k) d.s[k] = a.col(k).norm() > 1e-12 ? a.col(k).norm() : 1.0;
      a = a * d.s.cwiseInverse().asDiagonal();
      d.r = Eigen::Quaterniond(a).normalized();
    } else {
      if (n.translation.size() == 3) d.t = Eigen::Vector3d(n.translation[0], n.translation[1], n.translation[2]);
      if (n.rotation.size() == 4) d.r = Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]).normalized();
      if (n.scale.size() == 3) d.s = Eigen::Vector3d(n.scale[0], n.scale[1], n.scale[2]);
    }
    for (int ch : n.children) {
      if (ch < 0 || static_cast<size_t>(ch) >= nn || c.nodes_[static_cast<size_t>(ch)].parent >= 0 || ch == static_cast<int>(i))
        throw InputError(path + ": its node tree is broken (node " + std::to_string(ch) + ")");
      c.nodes_[static_cast<size_t>(ch)].parent = static_cast<int>(i);
    }
  }
  // Parents before children; a cycle leaves nodes unvisited.
  std::vector<std::vector<int>> kids(nn);
  for (size_t i = 0; i < nn; ++i)
    if (c.nodes_[i].parent >= 0) kids[static_cast<size_t>(c.nodes_[i].parent)].push_back(static_cast<int>(i));
  for (size_t i = 0; i < nn; ++i)
    if (c.nodes_[i].parent < 0) c.order_.push_back(static_cast<int>(i));
  for (size_t k = 0; k < c.order_.size(); ++k)
    for (int ch : kids[static_cast<size_t>(c.order_[k])]) c.order_.push_back(ch);
  if (c.order_.size() != nn) throw InputError(path + ": its node tree has a cycle");

  // The humanoid bones: VRM 1.0, VRM 0.x, or by name.
  c.bone_node_.fill(-1);
  auto assign = [&](int bone, int node) {
    if (bone >= 0 && node >= 0 && static_cast<size_t>(node) < nn) c.bone_node_[static_cast<size_t>(bone)] = node;
  };
  std::string source = "node names";
  if (auto it = m.extensions.find("VRMC_vrm"); it != m.extensions.end()) {
    source = "VRM 1.0 humanoid";
    const tinygltf::Value& hb = it->second.Get("humanoid").Get("humanBones");
    if (hb.IsObject())
      for (const std::string& k : hb.Keys())
        if (const tinygltf::Value& n = hb.Get(k).Get("node"); n.IsNumber()) assign(bone_from_vrm_name(k), n.GetNumberAsInt());
  } else if (auto it0 = m.extensions.find("VRM"); it0 != m.extensions.end()) {
    source = "VRM 0.x humanoid";
    const tinygltf::Value& hb = it0->second.Get("humanoid").Get("humanBones");
    if (hb.IsArray())
      for (int i = 0; i < static_cast<int>(hb.ArrayLen()); ++i) {
        const tinygltf::Value& e = hb.Get(i);
        if (e.Get("bone").IsString() && e.Get("node").IsNumber()) assign(bone_from_vrm_name(e.Get("bone").Get<std::string>()), e.Get("node").GetNumberAsInt());
      }
  } else {
    Skeleton named;
    named.joints.resize(nn);
    for (size_t i = 0; i < nn; ++i) named.joints[i].name = m.nodes[i].name, named.joints[i].parent = c.nodes_[i].parent, named.joints[i].offset = c.nodes_[i].t;
    const std::vector<std::string> guessed = unity_humanoid_names(named);
    for (size_t i = 0; i < nn; ++i) {
      int b = -1;
      for (int k = 0; k < kHumanBones && b < 0; ++k)
        if (lowercase(m.nodes[i].name) == lowercase(human_bone_name(static_cast<HumanBone>(k)))) b = k;
      if (b < 0 && !guessed[i].empty()) b = human_bone_from_name(guessed[i].c_str());
      if (b >= 0 && c.bone_node_[static_cast<size_t>(b)] < 0) assign(b, static_cast<int>(i));
    }
  }
  // A root guessed to be the hips is not yet a humanoid: it takes limbs.
  std::string missing;
  int found = 0;
  for (int b = 1; b < kHumanBones; ++b) found += c.has(b);
  for (int b = 0; b < kHumanBones; ++b) {
    if (human_bone_required(b) && !c.has(b)) missing += (missing.empty() ? "" : ", ") + std::string(human_bone_name(static_cast<HumanBone>(b)));
  }
  if (found == 0) throw InputError(path + ": no humanoid bones (no VRM humanoid, and no node is named like a hip, spine, arm or leg)");
  if (!missing.empty()) throw InputError(path + ": its " + source + " lack the humanoid bones " + missing);
  for (int b = 0; b < kHumanBones; ++b)
    if (c.has(b)) c.nodes_[static_cast<size_t>(c.bone_node_[static_cast<size_t>(b)])].bone = b;

  // Meshes: every mesh node of the file; a skinned one through its skin's joints, an unskinned one
  // rigidly on its own node (a hat on the head follows the head).
  std::vector<int> skin_slot(m.skins.size(), -1);
  for (size_t ni = 0; ni < nn; ++ni) {
    const tinygltf::Node& n = m.nodes[ni];
    if (n.mesh < 0) continue;
    if (n.mesh >= static_cast<int>(m.meshes.size())) throw InputError(path + ": node " + std::to_string(ni) + " has no such mesh");
    int base = 0;
    size_t joints = 1;
    if (n.skin >= 0) {
      if (n.skin >= static_cast<int>(m.skins.size())) throw InputError(path + ": no such skin");
      const tinygltf::Skin& sk = m.skins[static_cast<size_t>(n.skin)];
      joints = sk.joints.size();
      if (skin_slot[static_cast<size_t>(n.skin)] < 0) {
        skin_slot[static_cast<size_t>(n.skin)] = static_cast<int>(c.slot_node_.size());
        std::vector<float> ibm;
        if (sk.inverseBindMatrices >= 0) ibm = read_accessor(m, sk.inverseBindMatrices, 16, path + ": skin");
        for (size_t k = 0; k < sk.joints.size(); ++k) {
          if (sk.joints[k] < 0 || static_cast<size_t>(sk.joints[k]) >= nn) throw InputError(path + ": a skin names no such node");
          c.slot_node_.push_back(sk.joints[k]);
          Eigen::Matrix4d mm = Eigen::Matrix4d::Identity();
          if (ibm.size() >= (k + 1) * 16)
            for (int e = 0; e < 16; ++e) mm(e % 4, e / 4) = ibm[k * 16 + static_cast<size_t>(e)];
          c.slot_ibm_.push_back(mm);
        }
      }
      base = skin_slot[static_cast<size_t>(n.skin)];
    } else {
      base = static_cast<int>(c.slot_node_.size());
      c.slot_node_.push_back(static_cast<int>(ni));
      c.slot_ibm_.push_back(Eigen::Matrix4d::Identity());
    }
    if (c.slot_node_.size() > 65535) throw InputError(path + ": too many joints");
    for (const tinygltf::Primitive& pr : m.meshes[static_cast<size_t>(n.mesh)].primitives) {
      if (pr.mode != -1 && pr.mode != TINYGLTF_MODE_TRIANGLES) continue;
      auto attr = [&](const char* k) {
        const auto it = pr.attributes.find(k);
        return it == pr.attributes.end() ? -1 : it->second;
      };
      if (attr("POSITION") < 0) continue;
      const std::string what = path + ": mesh " + std::to_string(n.mesh);
      const std::vector<float> pos = read_accessor(m, attr("POSITION"), 3, what);
      const size_t nv = pos.size() / 3;
      if (c.vertices.size() + nv > kMaxVertices) throw InputError(path + ": more than " + std::to_string(kMaxVertices) + " vertices");
      std::vector<float> nrm, uv, jw, ww;
      if (attr("NORMAL") >= 0) nrm = read_accessor(m, attr("NORMAL"), 3, what);
      if (attr("TEXCOORD_0") >= 0) uv = read_accessor(m, attr("TEXCOORD_0"), 2, what);
      if (n.skin >= 0 && attr("JOINTS_0") >= 0 && attr("WEIGHTS_0") >= 0)
        jw = read_accessor(m, attr("JOINTS_0"), 4, what), ww = read_accessor(m, attr("WEIGHTS_0"), 4, what);
      const auto first_vertex = static_cast<std::uint32_t>(c.vertices.size());
      for (size_t v = 0; v < nv; ++v) {
        CharacterVertex cv{};
        for (int k = 0; k < 3; ++k) cv.pos[k] = pos[v * 3 + static_cast<size_t>(k)];
        if (nrm.size() == pos.size())
          for (int k = 0; k < 3; ++k) cv.nrm[k] = nrm[v * 3 + static_cast<size_t>(k)];
        if (uv.size() == nv * 2) cv.uv[0] = uv[v * 2], cv.uv[1] = uv[v * 2 + 1];
        float sum = 0;
        if (jw.size() == nv * 4 && ww.size() == nv * 4)
          for (int k = 0; k < 4; ++k) {
            const auto j = static_cast<size_t>(jw[v * 4 + static_cast<size_t>(k)]);
            const float w = std::max(0.0f, ww[v * 4 + static_cast<size_t>(k)]);
            cv.joints[k] = static_cast<std::uint16_t>(base + static_cast<int>(j < joints ? j : 0));
            cv.weights[k] = j < joints ? w : 0.0f;
            sum += cv.weights[k];
          }
        if (sum <= 1e-6) {
          cv.joints[0] = static_cast<std::uint16_t>(base), cv.weights[0] = 1, sum = 1;
          for (int k = 1; k < 4; ++k) cv.joints[k] = static_cast<std::uint16_t>(base), cv.weights[k] = 0;
        }
        for (float& w : cv.weights) w /= sum;
        c.vertices.push_back(cv);
      }
      std::vector<std::uint32_t> idx;
      if (pr.indices >= 0) idx = read_indices(m, pr.indices, what);
      else
        for (std::uint32_t v = 0; v < nv; ++v) idx.push_back(v);
      idx.resize(idx.size() / 3 * 3);
      CharacterPart part;
      part.first = static_cast<std::uint32_t>(c.indices.size());
      for (std::uint32_t i : idx) {
        if (i >= nv) throw InputError(what + ": an index past its vertices");
        c.indices.push_back(first_vertex + i);
      }
      part.count = static_cast<std::uint32_t>(idx.size());
      if (nrm.size() != pos.size()) {  // no normals in the file: smooth ones from the triangles
        for (size_t t = 0; t + 2 < idx.size(); t += 3) {
          CharacterVertex* tv[3] = {&c.vertices[first_vertex + idx[t]], &c.vertices[first_vertex + idx[t + 1]], &c.vertices[first_vertex + idx[t + 2]]};
          const Eigen::Vector3f a(tv[0]->pos), b(tv[1]->pos), d(tv[2]->pos);
          const Eigen::Vector3f fn = (b - a).cross(d - a);
          for (auto* x : tv)
            for (int k = 0; k < 3; ++k) x->nrm[k] += fn[k];
        }
      }
      if (pr.material >= 0 && pr.material < static_cast<int>(m.materials.size())) {
        const auto& pbr = m.materials[static_cast<size_t>(pr.material)].pbrMetallicRoughness;
        if (pbr.baseColorFactor.size() == 4)
          part.color = Eigen::Vector4f(static_cast<float>(pbr.baseColorFactor[0]), static_cast<float>(pbr.baseColorFactor[1]),
                                       static_cast<float>(pbr.baseColorFactor[2]), static_cast<float>(pbr.baseColorFactor[3]));
        const int tex = pbr.baseColorTexture.index;
        if (tex >= 0 && tex < static_cast<int>(m.textures.size()) && uv.size() == nv * 2) {
          const int src = m.textures[static_cast<size_t>(tex)].source;
          if (src >= 0 && src < static_cast<int>(m.images.size())) {
            const tinygltf::Image& im = m.images[static_cast<size_t>(src)];
            if (im.bits == 8 && (im.component == 3 || im.component == 4) && im.width > 0 && im.height > 0 &&
                im.image.size() == static_cast<size_t>(im.width) * static_cast<size_t>(im.height) * static_cast<size_t>(im.component)) {
              CharacterImage ci;
              ci.width = im.width, ci.height = im.height;
              ci.rgba.resize(static_cast<size_t>(im.width) * static_cast<size_t>(im.height) * 4);
              for (size_t p = 0; p < static_cast<size_t>(im.width) * static_cast<size_t>(im.height); ++p)
                for (int k = 0; k < 4; ++k)
                  ci.rgba[p * 4 + static_cast<size_t>(k)] = k < im.component ? im.image[p * static_cast<size_t>(im.component) + static_cast<size_t>(k)] : 255;
              part.image = static_cast<int>(c.images.size());
              c.images.push_back(std::move(ci));
            }
          }
        }
      }
      c.parts.push_back(part);
    }
  }
  if (c.indices.empty()) throw InputError(path + ": no mesh to draw");
  for (CharacterVertex& v : c.vertices) {
    Eigen::Map<Eigen::Vector3f> nv(v.nrm);
    if (nv.norm() > 1e-12) nv.normalize();
    else nv = Eigen::Vector3f::UnitY();
  }
  c.to_tpose();
  return c;
}

// World transforms of every node: the T-pose's local rotations, or, for the humanoid's bones, the
// given world rotations; the hips placed at `hips`. The facing correction sits above the roots.
void CharacterModel::forward(CharacterPose& out, const std::array<Eigen::Quaterniond, kHumanBones>* wb, const Eigen::Vector3d* hips) const {
  out.world.resize(nodes_.size());
  out.world_rot.resize(nodes_.size());
  Eigen::Matrix4d root = Eigen::Matrix4d::Identity();
  root.block<3, 3>(0, 0) = facing_.toRotationMatrix();
  root.block<3, 1>(0, 3) = lift_;
  for (int i : order_) {
    const Node& n = nodes_[static_cast<size_t>(i)];
    const Eigen::Matrix4d& pm = n.parent >= 0 ? out.world[static_cast<size_t>(n.parent)] : root;
    const Eigen::Quaterniond& pr = n.parent >= 0 ? out.world_rot[static_cast<size_t>(n.parent)] : facing_;
    Eigen::Quaterniond r = n.r;
    if (wb && n.bone >= 0) r = (pr.conjugate() * (*wb)[static_cast<size_t>(n.bone)]).normalized();
    Eigen::Vector3d t = n.t;
    if (hips && n.bone == index_of(HumanBone::Hips)) t = (pm.inverse() * hips->homogeneous()).head<3>();
    out.world_rot[static_cast<size_t>(i)] = (pr * r).normalized();
    out.world[static_cast<size_t>(i)] = pm * trs(t, r, n.s);
  }
  out.skin.resize(slot_node_.size());
  for (size_t k = 0; k < slot_node_.size(); ++k) out.skin[k] = (out.world[static_cast<size_t>(slot_node_[k])] * slot_ibm_[k]).cast<float>();
  for (int b = 0; b < kHumanBones; ++b) {
    const int node = bone_node_[static_cast<size_t>(b)];
    out.bones[static_cast<size_t>(b)] = node >= 0 ? out.world[static_cast<size_t>(node)].block<3, 1>(0, 3)
                                                  : out.bones[static_cast<size_t>(std::max(0, human_bone_parent(b)))];
  }
  out.samples.resize(sample_vertex_.size());
  out.lowest = 1e300;
  for (size_t s = 0; s < sample_vertex_.size(); ++s) {
    const CharacterVertex& v = vertices[sample_vertex_[s]];
    Eigen::Vector4f p = Eigen::Vector4f::Zero();
    for (int k = 0; k < 4; ++k)
      if (v.weights[k] > 0) p += v.weights[k] * (out.skin[v.joints[k]] * Eigen::Vector4f(v.pos[0], v.pos[1], v.pos[2], 1.0f));
    out.samples[s] = p.head<3>().cast<double>();
    out.lowest = std::min(out.lowest, out.samples[s].y());
  }
}

void CharacterModel::to_tpose() {
  CharacterPose p;
  // Facing: the model's left (left arm minus right arm, or left leg minus right leg) turned onto +X.
  forward(p, nullptr, nullptr);
  auto at = [&](HumanBone b) { return p.world[static_cast<size_t>(bone_node_[static_cast<size_t>(index_of(b))])].block<3, 1>(0, 3).eval(); };
  Eigen::Vector3d left = at(HumanBone::LeftUpperArm) - at(HumanBone::RightUpperArm);
  left.y() = 0;
  if (left.norm() < 1e-9) left = at(HumanBone::LeftUpperLeg) - at(HumanBone::RightUpperLeg), left.y() = 0;
  // (about +Y only: a model facing -Z, as VRM 0.x, turns round rather than over)
  if (left.norm() > 1e-9) facing_ = Eigen::Quaterniond(Eigen::AngleAxisd(std::atan2(left.z(), left.x()), Eigen::Vector3d::UnitY()));
  forward(p, nullptr, nullptr);
  // Bone by bone from the hips outwards, each swung to point the way the T-pose says; the hips and
  // the highest spine bone also turned so that hip-to-hip and shoulder-to-shoulder lie along +X.
  auto rotate_world = [&](int node, const Eigen::Quaterniond& delta) {
    const Node& n = nodes_[static_cast<size_t>(node)];
    const Eigen::Quaterniond pr = n.parent >= 0 ? p.world_rot[static_cast<size_t>(n.parent)] : facing_;
    nodes_[static_cast<size_t>(node)].r = (pr.conjugate() * delta * p.world_rot[static_cast<size_t>(node)]).normalized();
    forward(p, nullptr, nullptr);
  };
  int top_spine = index_of(HumanBone::Spine);
  for (HumanBone b : {HumanBone::Chest, HumanBone::UpperChest})
    if (has(index_of(b))) top_spine = index_of(b);
  for (int b = 0; b < kHumanBones; ++b) {
    if (!has(b)) continue;
    int target = -1;
    for (int t = human_bone_chain_next(b); t >= 0 && target < 0; t = human_bone_chain_next(t))
      if (has(t)) target = t;
    const int node = bone_node_[static_cast<size_t>(b)];
    const Eigen::Vector3d here = p.world[static_cast<size_t>(node)].block<3, 1>(0, 3);
    const Eigen::Vector3d dir = target >= 0 ? Eigen::Vector3d(p.world[static_cast<size_t>(bone_node_[static_cast<size_t>(target)])].block<3, 1>(0, 3) - here)
                                            : Eigen::Vector3d::Zero();
    if (b == index_of(HumanBone::Hips)) {
      rotate_world(node, align_frame(at(HumanBone::LeftUpperLeg) - at(HumanBone::RightUpperLeg), dir));
    } else if (b == top_spine) {
      rotate_world(node, align_frame(at(HumanBone::LeftUpperArm) - at(HumanBone::RightUpperArm), dir));
    } else if (dir.norm() > 1e-9) {
      rotate_world(node, Eigen::Quaterniond::FromTwoVectors(dir, human_bone_rest_direction(b)));
    }
  }
  for (int b = 0; b < kHumanBones; ++b)
    tpose_world_[static_cast<size_t>(b)] = has(b) ? p.world_rot[static_cast<size_t>(bone_node_[static_cast<size_t>(b)])] : Eigen::Quaterniond::Identity();
  // Surface samples, evenly through the vertex list, and the bone each follows most.
  sample_vertex_.clear();
  const size_t step = std::max<size_t>(1, vertices.size() / kSamples);
  for (size_t v = 0; v < vertices.size(); v += step) sample_vertex_.push_back(static_cast<std::uint32_t>(v));
  sample_bone_.clear();
  for (std::uint32_t v : sample_vertex_) {
    const CharacterVertex& cv = vertices[v];
    const int k = static_cast<int>(std::max_element(cv.weights, cv.weights + 4) - cv.weights);
    int node = slot_node_[cv.joints[k]];
    while (node >= 0 && nodes_[static_cast<size_t>(node)].bone < 0) node = nodes_[static_cast<size_t>(node)].parent;
    sample_bone_.push_back(node >= 0 ? nodes_[static_cast<size_t>(node)].bone : 0);
  }
  // Size and stance from every vertex in the T-pose; then the soles onto y 0.
  forward(p, nullptr, nullptr);
  double lo = 1e300, hi = -1e300;
  for (const CharacterVertex& v : vertices) {
    Eigen::Vector4f q = Eigen::Vector4f::Zero();
    for (int k = 0; k < 4; ++k)
      if (v.weights[k] > 0) q += v.weights[k] * (p.skin[v.joints[k]] * Eigen::Vector4f(v.pos[0], v.pos[1], v.pos[2], 1.0f));
    lo = std::min(lo, static_cast<double>(q.y())), hi = std::max(hi, static_cast<double>(q.y()));
  }
  height_ = std::max(1e-3, hi - lo);
  hip_height_ = std::max(1e-3, p.bones[0].y() - lo);
  const Eigen::Vector3d h = p.bones[0];
  lift_ = Eigen::Vector3d(-h.x(), -lo, -h.z());
}

void CharacterModel::rest(CharacterPose& out) const { forward(out, nullptr, nullptr); }

void CharacterModel::pose(const HumanoidPose& hp, CharacterPose& out) const {
  std::array<Eigen::Quaterniond, kHumanBones> canon, wb;
  for (int b = 0; b < kHumanBones; ++b) {
    const int parent = human_bone_parent(b);
    canon[static_cast<size_t>(b)] = parent < 0 ? hp.local[0] : canon[static_cast<size_t>(parent)] * hp.local[static_cast<size_t>(b)];
    wb[static_cast<size_t>(b)] = canon[static_cast<size_t>(b)] * tpose_world_[static_cast<size_t>(b)];
  }
  forward(out, &wb, &hp.hips);
}

}  // namespace d2m::viewer
