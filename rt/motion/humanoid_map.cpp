#include "humanoid_map.hpp"

#include <algorithm>
#include <cctype>

namespace d2m {
namespace {

struct Parsed {
  char side = 0;     // 'L', 'R' or 0
  std::string core;  // lowercase, without side marks and rig prefixes
};

Parsed parse(const std::string& name) {
  std::string n = name;
  for (const char* prefix : {"CC_Base_", "mixamorig:", "Bip01_", "Bip001_"})
    if (n.rfind(prefix, 0) == 0) n = n.substr(std::string(prefix).size());
  Parsed p;
  auto lower = [](std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
  };
  const std::string l = lower(n);
  if (l.rfind("left", 0) == 0) p.side = 'L', n = n.substr(4);
  else if (l.rfind("right", 0) == 0) p.side = 'R', n = n.substr(5);
  else if (l.size() > 2 && (l.rfind("l_", 0) == 0 || l.rfind("r_", 0) == 0)) p.side = static_cast<char>(std::toupper(l[0])), n = n.substr(2);
  else if (l.size() > 2 && (l.ends_with("_l") || l.ends_with("_r"))) p.side = static_cast<char>(std::toupper(l.back())), n = n.substr(0, n.size() - 2);
  else if (n.size() > 1 && (n[0] == 'l' || n[0] == 'r' || n[0] == 'L' || n[0] == 'R') && std::isupper(static_cast<unsigned char>(n[1])))
    p.side = static_cast<char>(std::toupper(n[0])), n = n.substr(1);  // lShldr, rThigh, LHipJoint
  p.core = lower(n);
  return p;
}

bool has(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

}  // namespace

std::vector<std::string> unity_humanoid_names(const Skeleton& s) {
  std::vector<std::string> out(s.joints.size());
  std::vector<bool> used_spine;
  int spine_count = 0;
  bool have_neck = false, have_head = false, have_chest_word = false;
  for (const Joint& j : s.joints) have_chest_word = have_chest_word || parse(j.name).core == "chest";
  for (size_t i = 0; i < s.joints.size(); ++i) {
    const Parsed p = parse(s.joints[i].name);
    const std::string& c = p.core;
    static const char* helpers[] = {"twist", "share", "thumb", "index", "mid", "ring", "pinky", "eye", "jaw", "teeth",
                                    "tongue", "breast", "ribs", "facial", "nub", "end", "hipjoint", "buttock"};
    if (std::any_of(std::begin(helpers), std::end(helpers), [&](const char* h) { return has(c, h); })) continue;
    std::string part;
    if (p.side) {
      if (has(c, "thigh") || has(c, "upleg") || has(c, "upperleg")) part = "UpperLeg";
      else if (has(c, "shin") || has(c, "calf") || has(c, "lowerleg") || has(c, "knee") || c == "leg" || c == "lowleg") part = "LowerLeg";
      else if (has(c, "foot") || has(c, "ankle")) part = "Foot";
      else if (has(c, "toe")) part = "Toes";
      else if (has(c, "collar") || has(c, "clavicle") || c == "shoulder") part = "Shoulder";
      else if (has(c, "forearm") || has(c, "lowerarm") || has(c, "lowarm") || has(c, "elbow")) part = "LowerArm";
      else if (has(c, "shldr") || has(c, "upperarm") || has(c, "uparm") || c == "arm") part = "UpperArm";
      else if (has(c, "hand") || has(c, "wrist")) part = "Hand";
      if (!part.empty()) {
        const std::string name = std::string(p.side == 'L' ? "Left" : "Right") + part;
        if (std::find(out.begin(), out.end(), name) == out.end()) out[i] = name;
      }
      continue;
    }
    if (c == "chest" && have_chest_word) {
      out[i] = "Chest";
    } else if (has(c, "spine") || has(c, "abdomen") || has(c, "waist") || has(c, "lowerback") || c == "chest") {
      // Up the spine: Spine, then Chest (unless a joint is called chest), then UpperChest.
      static const char* chain[] = {"Spine", "Chest", "UpperChest"};
      int k = spine_count++;
      if (have_chest_word && k >= 1) k = 2;
      if (k < 3 && std::find(out.begin(), out.end(), chain[k]) == out.end()) out[i] = chain[k];
    } else if (has(c, "neck") && !have_neck) {
      out[i] = "Neck", have_neck = true;
    } else if (has(c, "head") && !have_head) {
      out[i] = "Head", have_head = true;
    }
  }
  // The hips by structure: the joint the legs and the spine part from (Bandai's floor-level root and
  // Character Creator's pelvis helper are not it); the first joint when there are no legs to go by.
  auto find = [&](const char* name) {
    const auto it = std::find(out.begin(), out.end(), name);
    return it == out.end() ? -1 : static_cast<int>(it - out.begin());
  };
  auto ancestors = [&](int j) {
    std::vector<int> a;
    for (; j >= 0; j = s.joints[static_cast<size_t>(j)].parent) a.push_back(j);
    return a;
  };
  int hips = 0;
  const int l = find("LeftUpperLeg"), r = find("RightUpperLeg");
  int top = find("Spine");
  if (top < 0) top = find("Neck");
  if (top < 0) top = find("Head");
  if (l >= 0 && r >= 0) {
    std::vector<int> common = ancestors(l);
    for (int other : {r, top}) {
      if (other < 0) continue;
      const auto a = ancestors(other);
      std::erase_if(common, [&](int j) { return std::find(a.begin(), a.end(), j) == a.end(); });
    }
    if (!common.empty()) hips = common.front();  // the lowest common ancestor
  }
  if (!s.joints.empty()) out[static_cast<size_t>(hips)] = "Hips";
  return out;
}

}  // namespace d2m
