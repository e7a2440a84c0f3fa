#pragma once
// A skinned character from a glTF 2.0 / VRM file (tinygltf), posed by the canonical humanoid
// (rt/motion/humanoid). The humanoid's bones are found from VRM 1.0's or VRM 0.x's bone map, else by
// the nodes' names (Unity's names, then rt/motion/humanoid_map's guesses). Whatever the file's rest
// pose (an A-pose, bones with rest rotations, a model facing -Z as VRM 0.x does), the character is
// first put in the canonical T-pose, facing +Z: each humanoid bone swung to point where the T-pose
// says. A canonical pose's world rotations are then applied on top of that T-pose, so rest-pose
// differences are retargeted, not ignored. Nodes that are not humanoid bones (fingers, hair, twist
// bones) keep their rest relative to their parents.
//
// This class is the CPU side (no GL): loading, posing, and the skinning matrices the GPU uses.
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "rt/motion/humanoid.hpp"
#include "rt/motion/humanoid_retarget.hpp"

namespace d2m::viewer {

struct CharacterVertex {
  float pos[3], nrm[3], uv[2];
  std::uint16_t joints[4];
  float weights[4];
};

struct CharacterPart {  // one glTF primitive
  std::uint32_t first = 0, count = 0;  // into the index list
  Eigen::Vector4f color{1, 1, 1, 1};
  int image = -1;  // into CharacterModel::images, -1 untextured
};

struct CharacterImage {
  int width = 0, height = 0;
  std::vector<unsigned char> rgba;
};

// Per dancer: the pose's skinning matrices and where the body is.
struct CharacterPose {
  std::vector<Eigen::Matrix4f> skin;                  // one per skinning slot
  std::array<Eigen::Vector3d, kHumanBones> bones{};   // world positions of the humanoid's bones (absent: the parent's)
  std::vector<Eigen::Vector3d> samples;               // a few hundred skinned surface points
  double lowest = 0;                                  // the lowest sample's height
  std::vector<Eigen::Matrix4d> world;                 // scratch: node world matrices
  std::vector<Eigen::Quaterniond> world_rot;
};

class CharacterModel {
 public:
  // Throws InputError with the reason: not glTF, unreadable, too big, no skinned mesh, no humanoid bones.
  static CharacterModel load(const std::string& path);
  // The project's default character, data/characters/mannequin.glb (next to the binary or in the source).
  static std::string default_path();

  // A canonical pose onto this character: local rotations against the T-pose, hips in metres.
  void pose(const HumanoidPose& hp, CharacterPose& out) const;
  void rest(CharacterPose& out) const;  // the T-pose, standing with its soles at y 0
  std::string name;
  double hip_height() const { return hip_height_; }  // above the soles in the T-pose, metres
  double height() const { return height_; }          // of the T-pose
  bool has(int bone) const { return bone_node_[static_cast<size_t>(bone)] >= 0; }
  // Which humanoid bone each surface sample follows most (for contact shadows).
  const std::vector<int>& sample_bone() const { return sample_bone_; }

  std::vector<CharacterVertex> vertices;
  std::vector<std::uint32_t> indices;
  std::vector<CharacterPart> parts;
  std::vector<CharacterImage> images;
  std::size_t slots() const { return slot_node_.size(); }

 private:
  struct Node {
    int parent = -1;
    Eigen::Vector3d t = Eigen::Vector3d::Zero(), s = Eigen::Vector3d::Ones();
    Eigen::Quaterniond r = Eigen::Quaterniond::Identity();  // the T-pose's local rotation once loaded
    int bone = -1;                                           // the humanoid bone it is, or -1
  };
  void forward(CharacterPose& out, const std::array<Eigen::Quaterniond, kHumanBones>* world_bones, const Eigen::Vector3d* hips) const;
  void to_tpose();

  std::vector<Node> nodes_;
  std::vector<int> order_;  // parents before children
  std::array<int, kHumanBones> bone_node_{};
  std::array<Eigen::Quaterniond, kHumanBones> tpose_world_{};
  Eigen::Quaterniond facing_ = Eigen::Quaterniond::Identity();  // turns the file's model to face +Z
  Eigen::Vector3d lift_ = Eigen::Vector3d::Zero();               // puts the T-pose's soles at y 0
  std::vector<int> slot_node_;
  std::vector<Eigen::Matrix4d> slot_ibm_;
  std::vector<std::uint32_t> sample_vertex_;
  std::vector<int> sample_bone_;
  double hip_height_ = 0.93, height_ = 1.7;
};

}  // namespace d2m::viewer
