// SPDX-License-Identifier: MIT
// Unknown humanoid rigs map themselves (docs/format/import.md §3.2): one small
// T-pose BVH per naming family, written here, and the real rigs in shared/data.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <sstream>
#include <tuple>

#include "golden.hpp"
#include "import_test_util.hpp"
#include "signts/codec/bone_set.hpp"
#include "signts/codec/skeleton.hpp"
#include "signts/core/file.hpp"
#include "signts/import/bvh.hpp"
#include "signts/import/importer.hpp"
#include "signts/import/rig_map.hpp"

namespace signts::import {
namespace {

namespace fs = std::filesystem;

// Links of the test rig. A family names each (side 'L'/'R', finger segment 1..4);
// an empty name leaves the joint out.
enum class R {
  Root,
  Hips,
  Spine,
  Spine1,
  Spine2,
  Chest,
  Neck,
  Head,
  Clav,
  Upper,
  Fore,
  Hand,
  Thigh,
  Shin,
  Finger
};
using Namer = std::function<std::string(R, char side, int finger, int seg)>;

struct Family {
  std::string label;
  Namer name;
  int finger_segments = 3;  // joints per finger (a 4th, Mixamo's, is the tip)
  bool fingers = true;
};

const char* kFingerWords[5] = {"Thumb", "Index", "Middle", "Ring", "Pinky"};

// One joint of the text: name, offset (cm), children.
struct J {
  std::string name;
  glm::dvec3 offset;
  std::vector<J> kids;
  glm::dvec3 end{0.0};
};

void write_joint(const J& j, int depth, bool root, std::string& out, std::vector<std::string>& order) {
  const std::string ind(static_cast<std::size_t>(depth) * 2, ' ');
  char off[96];
  std::snprintf(off, sizeof off, "%.4f %.4f %.4f", j.offset.x, j.offset.y, j.offset.z);
  out += ind + (root ? "ROOT " : "JOINT ") + j.name + "\n" + ind + "{\n" + ind + "  OFFSET " + off + "\n";
  out += ind + (root ? "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
                     : "  CHANNELS 3 Zrotation Xrotation Yrotation\n");
  order.push_back(j.name);
  for (const auto& k : j.kids) write_joint(k, depth + 1, false, out, order);
  if (j.kids.empty()) {
    std::snprintf(off, sizeof off, "%.4f %.4f %.4f", j.end.x, j.end.y, j.end.z);
    out += ind + "  End Site\n" + ind + "  {\n" + ind + "    OFFSET " + off + "\n" + ind + "  }\n";
  }
  out += ind + "}\n";
}

// Adds `j` under `parent`, or splices its children in when the family leaves it out.
void put(std::vector<J>& parent, J j) {
  if (!j.name.empty()) {
    parent.push_back(std::move(j));
    return;
  }
  for (auto& k : j.kids) {
    k.offset += j.offset;
    parent.push_back(std::move(k));
  }
}

// A T-pose humanoid whose joints sit at our rest joints (in cm: scale 10 to our mm),
// arms along ±X, facing +Z.
J arm(const Family& f, char s) {
  const double x = s == 'L' ? 1 : -1;
  J hand{f.name(R::Hand, s, 0, 0), {26 * x, 0, 0}, {}, {9 * x, 0, 0}};
  if (f.fingers)
    for (int fi = 0; fi < 5; ++fi) {
      const glm::dvec3 base = fi == 0 ? glm::dvec3(2 * x, 0, 3) : glm::dvec3(9 * x, 0, 2.0 - fi);
      J* at = &hand;
      for (int seg = 1; seg <= f.finger_segments; ++seg) {
        at->kids.push_back(J{
            f.name(R::Finger, s, fi, seg),
            seg == 1 ? base : glm::dvec3(3 * x, 0, 0),
            {},
            seg == f.finger_segments && f.finger_segments == 3 ? glm::dvec3(2 * x, 0, 0) : glm::dvec3(0.0)});
        at = &at->kids.back();
      }
    }
  J fore{f.name(R::Fore, s, 0, 0), {29 * x, 0, 0}, {}, {}};
  fore.kids.push_back(std::move(hand));
  J upper{f.name(R::Upper, s, 0, 0), {15.5 * x, 2, -2}, {}, {}};
  upper.kids.push_back(std::move(fore));
  J clav{f.name(R::Clav, s, 0, 0), {2.5 * x, 10, 2}, {}, {}};
  clav.kids.push_back(std::move(upper));
  return clav;
}

J leg(const Family& f, char s) {
  const double x = s == 'L' ? 1 : -1;
  J shin{f.name(R::Shin, s, 0, 0), {0.2 * x, -44, 0}, {}, {0, -44, 0}};
  J thigh{f.name(R::Thigh, s, 0, 0), {9 * x, -2, 0}, {}, {}};
  thigh.kids.push_back(std::move(shin));
  return thigh;
}

// Root motion per frame: root position (cm); the left forearm turns by `elbow_deg` about Y.
std::string humanoid_bvh(const Family& f, const std::vector<glm::dvec3>& root_cm,
                         const std::vector<double>& elbow_deg) {
  J head{f.name(R::Head, 0, 0, 0), {0, 10, 0}, {}, {0, 22, 0}};
  J neck{f.name(R::Neck, 0, 0, 0), {0, 13, 0}, {}, {}};
  neck.kids.push_back(std::move(head));
  J chest{f.name(R::Chest, 0, 0, 0), {0, 10, 0}, {}, {}};
  chest.kids.push_back(std::move(neck));
  put(chest.kids, arm(f, 'L'));
  put(chest.kids, arm(f, 'R'));
  // Spine joints at 110, 115 and 120 cm (those a family leaves out are spliced away).
  J spine2{f.name(R::Spine2, 0, 0, 0), {0, 5, 0}, {}, {}};
  put(spine2.kids, std::move(chest));
  J spine1{f.name(R::Spine1, 0, 0, 0), {0, 5, 0}, {}, {}};
  put(spine1.kids, std::move(spine2));
  J spine{f.name(R::Spine, 0, 0, 0), {0, 10, 0}, {}, {}};
  put(spine.kids, std::move(spine1));
  J hips{f.name(R::Hips, 0, 0, 0), {0, 0, 0}, {}, {}};
  put(hips.kids, std::move(spine));
  hips.kids.push_back(leg(f, 'L'));
  hips.kids.push_back(leg(f, 'R'));
  J root{f.name(R::Root, 0, 0, 0), {0, 100, 0}, {}, {}};
  std::vector<J> top;
  if (root.name.empty()) {
    hips.offset = root.offset;
    top.push_back(std::move(hips));
  } else {
    root.kids.push_back(std::move(hips));
    top.push_back(std::move(root));
  }
  std::string out = "HIERARCHY\n";
  std::vector<std::string> order;
  write_joint(top[0], 0, true, out, order);
  out += "MOTION\nFrames: " + std::to_string(root_cm.size()) + "\nFrame Time: 0.04\n";
  const std::string fore = f.name(R::Fore, 'L', 0, 0);
  for (std::size_t k = 0; k < root_cm.size(); ++k) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "%.4f %.4f %.4f 0 0 0", root_cm[k].x, root_cm[k].y, root_cm[k].z);
    out += buf;
    for (std::size_t j = 1; j < order.size(); ++j)
      out += order[j] == fore ? " 0 0 " + std::to_string(elbow_deg[k]) : std::string(" 0 0 0");
    out += "\n";
  }
  return out;
}

std::string sided(const std::string& pattern, char s) {  // "%s" -> L/R, "%side" -> Left/Right, "%l" -> l/r
  std::string out = pattern;
  auto rep = [&](const std::string& key, const std::string& l, const std::string& r) {
    for (auto p = out.find(key); p != std::string::npos; p = out.find(key))
      out.replace(p, key.size(), s == 'L' ? l : r);
  };
  rep("%side", "Left", "Right");
  rep("%s", "L", "R");
  rep("%l", "l", "r");
  return out;
}

std::vector<Family> families() {
  std::vector<Family> out;
  out.push_back({"unity", [](R r, char s, int fi, int seg) -> std::string {
                   switch (r) {
                     case R::Hips:
                       return "Hips";
                     case R::Spine:
                       return "Spine";
                     case R::Chest:
                       return "Chest";
                     case R::Neck:
                       return "Neck";
                     case R::Head:
                       return "Head";
                     case R::Clav:
                       return sided("Shoulder_%s", s);
                     case R::Upper:
                       return sided("UpperArm_%s", s);
                     case R::Fore:
                       return sided("LowerArm_%s", s);
                     case R::Hand:
                       return sided("Hand_%s", s);
                     case R::Thigh:
                       return sided("UpperLeg_%s", s);
                     case R::Shin:
                       return sided("LowerLeg_%s", s);
                     case R::Finger:
                       return std::string(kFingerWords[fi]) + std::to_string(seg) + sided("_%s", s);
                     default:
                       return "";
                   }
                 }});
  out.push_back({"mixamo",
                 [](R r, char s, int fi, int seg) -> std::string {
                   const std::string p = "mixamorig:";
                   switch (r) {
                     case R::Hips:
                       return p + "Hips";
                     case R::Spine:
                       return p + "Spine";
                     case R::Spine1:
                       return p + "Spine1";
                     case R::Chest:
                       return p + "Spine2";
                     case R::Neck:
                       return p + "Neck";
                     case R::Head:
                       return p + "Head";
                     case R::Clav:
                       return p + sided("%sideShoulder", s);
                     case R::Upper:
                       return p + sided("%sideArm", s);
                     case R::Fore:
                       return p + sided("%sideForeArm", s);
                     case R::Hand:
                       return p + sided("%sideHand", s);
                     case R::Thigh:
                       return p + sided("%sideUpLeg", s);
                     case R::Shin:
                       return p + sided("%sideLeg", s);
                     case R::Finger:
                       return p + sided("%sideHand", s) + kFingerWords[fi] + std::to_string(seg);
                     default:
                       return "";
                   }
                 },
                 4});
  out.push_back({"xsens",
                 [](R r, char s, int, int) -> std::string {
                   switch (r) {
                     case R::Hips:
                       return "Pelvis";
                     case R::Spine:
                       return "L5";
                     case R::Spine1:
                       return "L3";
                     case R::Spine2:
                       return "T12";
                     case R::Chest:
                       return "T8";
                     case R::Neck:
                       return "Neck";
                     case R::Head:
                       return "Head";
                     case R::Clav:
                       return sided("%sideShoulder", s);
                     case R::Upper:
                       return sided("%sideUpperArm", s);
                     case R::Fore:
                       return sided("%sideForeArm", s);
                     case R::Hand:
                       return sided("%sideHand", s);
                     case R::Thigh:
                       return sided("%sideUpperLeg", s);
                     case R::Shin:
                       return sided("%sideLowerLeg", s);
                     default:
                       return "";
                   }
                 },
                 3, false});
  out.push_back({"smpl", [](R r, char s, int fi, int seg) -> std::string {
                   static const char* kF[5] = {"thumb", "index", "middle", "ring", "pinky"};
                   switch (r) {
                     case R::Hips:
                       return "pelvis";
                     case R::Spine:
                       return "spine1";
                     case R::Spine1:
                       return "spine2";
                     case R::Chest:
                       return "spine3";
                     case R::Neck:
                       return "neck";
                     case R::Head:
                       return "head";
                     case R::Clav:
                       return sided("%l_collar", s);
                     case R::Upper:
                       return sided("%l_shoulder", s);
                     case R::Fore:
                       return sided("%l_elbow", s);
                     case R::Hand:
                       return sided("%l_wrist", s);
                     case R::Thigh:
                       return sided("%l_hip", s);
                     case R::Shin:
                       return sided("%l_knee", s);
                     case R::Finger:
                       return sided("%l_", s) + kF[fi] + std::to_string(seg);
                     default:
                       return "";
                   }
                 }});
  out.push_back({"biped", [](R r, char s, int fi, int seg) -> std::string {
                   const std::string side = sided("Bip01 %s ", s);
                   switch (r) {
                     case R::Root:
                       return "Bip01";
                     case R::Hips:
                       return "Bip01 Pelvis";
                     case R::Spine:
                       return "Bip01 Spine";
                     case R::Chest:
                       return "Bip01 Spine1";
                     case R::Neck:
                       return "Bip01 Neck";
                     case R::Head:
                       return "Bip01 Head";
                     case R::Clav:
                       return side + "Clavicle";
                     case R::Upper:
                       return side + "UpperArm";
                     case R::Fore:
                       return side + "Forearm";
                     case R::Hand:
                       return side + "Hand";
                     case R::Thigh:
                       return side + "Thigh";
                     case R::Shin:
                       return side + "Calf";
                     case R::Finger:
                       return side + "Finger" + std::to_string(fi) + (seg > 1 ? std::to_string(seg - 1) : "");
                     default:
                       return "";
                   }
                 }});
  out.push_back({"blender", [](R r, char s, int fi, int seg) -> std::string {
                   static const char* kF[5] = {"thumb", "f_index", "f_middle", "f_ring", "f_pinky"};
                   switch (r) {
                     case R::Hips:
                       return "hips";
                     case R::Spine:
                       return "spine";
                     case R::Spine1:
                       return "spine.001";
                     case R::Chest:
                       return "chest";
                     case R::Neck:
                       return "neck";
                     case R::Head:
                       return "head";
                     case R::Clav:
                       return sided("shoulder.%s", s);
                     case R::Upper:
                       return sided("upperarm.%s", s);
                     case R::Fore:
                       return sided("forearm.%s", s);
                     case R::Hand:
                       return sided("hand.%s", s);
                     case R::Thigh:
                       return sided("thigh.%s", s);
                     case R::Shin:
                       return sided("shin.%s", s);
                     case R::Finger:
                       return std::string(kF[fi]) + ".0" + std::to_string(seg) + sided(".%s", s);
                     default:
                       return "";
                   }
                 }});
  out.push_back({"daz", [](R r, char s, int fi, int seg) -> std::string {  // CMU conversions for Daz/Poser
                   static const char* kF[5] = {"Thumb", "Index", "Mid", "Ring", "Pinky"};
                   switch (r) {
                     case R::Hips:
                       return "hip";
                     case R::Spine:
                       return "abdomen";
                     case R::Chest:
                       return "chest";
                     case R::Neck:
                       return "neck";
                     case R::Head:
                       return "head";
                     case R::Clav:
                       return sided("%lCollar", s);
                     case R::Upper:
                       return sided("%lShldr", s);
                     case R::Fore:
                       return sided("%lForeArm", s);
                     case R::Hand:
                       return sided("%lHand", s);
                     case R::Thigh:
                       return sided("%lThigh", s);
                     case R::Shin:
                       return sided("%lShin", s);
                     case R::Finger:
                       return sided("%l", s) + kF[fi] + std::to_string(seg);
                     default:
                       return "";
                   }
                 }});
  out.push_back({"unreal", [](R r, char s, int fi, int seg) -> std::string {
                   static const char* kF[5] = {"thumb", "index", "middle", "ring", "pinky"};
                   switch (r) {
                     case R::Root:
                       return "root";
                     case R::Hips:
                       return "pelvis";
                     case R::Spine:
                       return "spine_01";
                     case R::Spine1:
                       return "spine_02";
                     case R::Chest:
                       return "spine_03";
                     case R::Neck:
                       return "neck_01";
                     case R::Head:
                       return "head";
                     case R::Clav:
                       return sided("clavicle_%l", s);
                     case R::Upper:
                       return sided("upperarm_%l", s);
                     case R::Fore:
                       return sided("lowerarm_%l", s);
                     case R::Hand:
                       return sided("hand_%l", s);
                     case R::Thigh:
                       return sided("thigh_%l", s);
                     case R::Shin:
                       return sided("calf_%l", s);
                     case R::Finger:
                       return std::string(kF[fi]) + "_0" + std::to_string(seg) + sided("_%l", s);
                     default:
                       return "";
                   }
                 }});
  out.push_back({"optitrack", [](R r, char s, int fi, int seg) -> std::string {  // Motive
                   switch (r) {
                     case R::Hips:
                       return "Hip";
                     case R::Spine:
                       return "Ab";
                     case R::Chest:
                       return "Chest";
                     case R::Neck:
                       return "Neck";
                     case R::Head:
                       return "Head";
                     case R::Clav:
                       return sided("%sShoulder", s);
                     case R::Upper:
                       return sided("%sUArm", s);
                     case R::Fore:
                       return sided("%sFArm", s);
                     case R::Hand:
                       return sided("%sHand", s);
                     case R::Thigh:
                       return sided("%sThigh", s);
                     case R::Shin:
                       return sided("%sShin", s);
                     case R::Finger:
                       return sided("%s", s) + kFingerWords[fi] + std::to_string(seg);
                     default:
                       return "";
                   }
                 }});
  out.push_back({"rokoko", [](R r, char s, int fi, int seg) -> std::string {
                   static const char* kSeg[4] = {"", "Proximal", "Medial", "Distal"};
                   switch (r) {
                     case R::Hips:
                       return "Hips";
                     case R::Spine:
                       return "Spine1";
                     case R::Spine1:
                       return "Spine2";
                     case R::Spine2:
                       return "Spine3";
                     case R::Chest:
                       return "Spine4";
                     case R::Neck:
                       return "Neck";
                     case R::Head:
                       return "Head";
                     case R::Clav:
                       return sided("%sideShoulder", s);
                     case R::Upper:
                       return sided("%sideArm", s);
                     case R::Fore:
                       return sided("%sideForeArm", s);
                     case R::Hand:
                       return sided("%sideHand", s);
                     case R::Thigh:
                       return sided("%sideThigh", s);
                     case R::Shin:
                       return sided("%sideShin", s);
                     case R::Finger:
                       return sided("%side", s) + kFingerWords[fi] + kSeg[seg];
                     default:
                       return "";
                   }
                 }});
  out.push_back({"kinect",
                 [](R r, char s, int, int) -> std::string {  // joint names; no clavicle
                   switch (r) {
                     case R::Hips:
                       return "SpineBase";
                     case R::Spine:
                       return "SpineMid";
                     case R::Chest:
                       return "SpineShoulder";
                     case R::Neck:
                       return "Neck";
                     case R::Head:
                       return "Head";
                     case R::Upper:
                       return sided("Shoulder%side", s);
                     case R::Fore:
                       return sided("Elbow%side", s);
                     case R::Hand:
                       return sided("Wrist%side", s);
                     case R::Thigh:
                       return sided("Hip%side", s);
                     case R::Shin:
                       return sided("Knee%side", s);
                     default:
                       return "";
                   }
                 },
                 3, false});
  return out;
}

// What the guess must give for a family: our bone -> joint name.
std::map<std::string, std::string> expected_map(const Family& f) {
  std::map<std::string, std::string> m;
  auto put_if = [&](const std::string& bone, const std::string& joint) {
    if (!joint.empty()) m[bone] = joint;
  };
  put_if("pelvis", f.name(R::Hips, 0, 0, 0));
  std::vector<std::string> spine;
  for (R r : {R::Spine, R::Spine1, R::Spine2, R::Chest})
    if (!f.name(r, 0, 0, 0).empty()) spine.push_back(f.name(r, 0, 0, 0));
  put_if("spine_lower", spine.front());
  if (spine.size() >= 3) put_if("spine_upper", spine[spine.size() / 2]);
  if (spine.size() >= 2) put_if("chest", spine.back());
  put_if("neck", f.name(R::Neck, 0, 0, 0));
  put_if("head", f.name(R::Head, 0, 0, 0));
  static const char* kOurs[5] = {"thumb", "index", "middle", "ring", "little"};
  for (char s : {'L', 'R'}) {
    const std::string p = s == 'L' ? "l_" : "r_";
    put_if(p + "clavicle", f.name(R::Clav, s, 0, 0));
    put_if(p + "upper_arm", f.name(R::Upper, s, 0, 0));
    put_if(p + "forearm", f.name(R::Fore, s, 0, 0));
    put_if(p + "wrist", f.name(R::Hand, s, 0, 0));
    put_if(p + "thigh", f.name(R::Thigh, s, 0, 0));
    put_if(p + "shin", f.name(R::Shin, s, 0, 0));
    if (f.fingers)
      for (int fi = 0; fi < 5; ++fi)
        for (int seg = 1; seg <= 3; ++seg)
          put_if(p + kOurs[fi] + std::to_string(seg + 1), f.name(R::Finger, s, fi, seg));
  }
  return m;
}

std::map<std::string, std::string> as_map(const RigMap& m) {
  std::map<std::string, std::string> out;
  for (const auto& e : m.entries) {
    EXPECT_TRUE(out.emplace(e.bone, e.joint).second) << "bone mapped twice: " << e.bone;
  }
  return out;
}

fs::path write_temp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("signts_rig_" + std::to_string(::getpid()) + "_" + name);
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

TEST(RigGuess, EveryNamingFamilyMapsItself) {
  for (const auto& f : families()) {
    auto bvh = parse_bvh(humanoid_bvh(f, {{0, 100, 0}}, {0}));
    ASSERT_TRUE(bvh.ok()) << f.label << ": " << bvh.error().message();
    auto m = guess_rig_map(*bvh, f.label + ".bvh");
    ASSERT_TRUE(m.ok()) << f.label << ": " << m.error().message();
    EXPECT_EQ(m->name, "auto");
    EXPECT_FALSE(m->pin_root);
    EXPECT_EQ(as_map(*m), expected_map(f)) << f.label << "\n" << format_rig_map(*m);
  }
}

// glm::vec3 direction of a bone (joint to its chain child joint) in object space.
glm::vec3 direction(const codec::Clip& clip, std::size_t frame, const char* from, const char* to) {
  const auto pos = test::joint_positions(clip, clip.frames[frame]);
  const auto& sk = clip.skeleton;
  return glm::normalize(pos[static_cast<std::size_t>(sk.find(to))] -
                        pos[static_cast<std::size_t>(sk.find(from))]);
}

TEST(RigGuess, GuessedRigsImportAndMoveTheRightBones) {
  for (const auto& f : families()) {
    const auto path = write_temp(f.label + ".bvh", humanoid_bvh(f, {{0, 100, 0}, {0, 100, 0}}, {0, 60}));
    ImportDetails d;
    auto clip = import_file(path.string(), {}, &d);
    fs::remove(path);
    ASSERT_TRUE(clip.ok()) << f.label << ": " << clip.error().message();
    ASSERT_TRUE(d.has_rig);
    EXPECT_EQ(d.rig.name, "auto");
    EXPECT_NE(clip->meta_value("source").find("rig auto"), std::string::npos);
    // Frame 0 is the source's T-pose: both arms straight out to the sides.
    EXPECT_GT(direction(*clip, 0, "l_upper_arm", "l_forearm").x, 0.99f) << f.label;
    EXPECT_GT(direction(*clip, 0, "l_forearm", "l_wrist").x, 0.99f) << f.label;
    EXPECT_LT(direction(*clip, 0, "r_forearm", "r_wrist").x, -0.99f) << f.label;
    // Frame 1: the left elbow turned 60 degrees about +Y: the forearm swings backward (-Z).
    const glm::vec3 fore = direction(*clip, 1, "l_forearm", "l_wrist");
    EXPECT_NEAR(fore.x, 0.5f, 0.01f) << f.label;
    EXPECT_NEAR(fore.z, -0.866f, 0.01f) << f.label;
    EXPECT_GT(direction(*clip, 1, "l_upper_arm", "l_forearm").x, 0.99f) << f.label;
    EXPECT_TRUE(clip->frames[1].group_valid(codec::Group::Body));
    EXPECT_TRUE(clip->frames[1].group_valid(codec::Group::LeftHand));
  }
}

TEST(RigGuess, RootTranslationMovesEveryBoneByTheScaledOffset) {
  const Family f = families()[0];
  // The rig's joints sit at our rest joints in cm: the documented scale is 10 mm per unit.
  const std::vector<glm::dvec3> root = {{0, 100, 0}, {3, 101, -2}, {6, 102, -4}};
  const auto path = write_temp("root.bvh", humanoid_bvh(f, root, {0, 0, 0}));
  auto clip = import_file(path.string());
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  const auto p0 = test::joint_positions(*clip, clip->frames[0]);
  for (std::size_t k = 1; k < 3; ++k) {
    const auto pk = test::joint_positions(*clip, clip->frames[k]);
    const glm::vec3 want = glm::vec3(root[k] - root[0]) * 10.0f;
    for (std::size_t b = 0; b < pk.size(); ++b) {
      EXPECT_NEAR(pk[b].x - p0[b].x, want.x, 0.01) << clip->skeleton.bones[b].name << " frame " << k;
      EXPECT_NEAR(pk[b].y - p0[b].y, want.y, 0.01) << clip->skeleton.bones[b].name << " frame " << k;
      EXPECT_NEAR(pk[b].z - p0[b].z, want.z, 0.01) << clip->skeleton.bones[b].name << " frame " << k;
    }
  }
  // Relative to the clip's median root position (frame 1): there the pelvis is at rest.
  EXPECT_NEAR(glm::length(clip->frames[1].bones[0].position - clip->skeleton.rest[0].position), 0.0f, 0.01f);
  // A map may keep the root in place.
  auto bvh = parse_bvh(core::read_text_file(path.string()).value());
  auto m = guess_rig_map(*bvh, "root.bvh");
  ASSERT_TRUE(m.ok());
  m->root_motion = false;
  const auto map_path = write_temp("root.map", format_rig_map(*m));
  ImportOptions o;
  o.map_file = map_path.string();
  auto fixed = import_file(path.string(), o);
  fs::remove(path);
  fs::remove(map_path);
  ASSERT_TRUE(fixed.ok()) << fixed.error().message();
  EXPECT_EQ(fixed->frames[2].bones[0].position, fixed->skeleton.rest[0].position);
  // ... and so may the caller (signts import --fixed-root).
  ImportOptions f_opt;
  f_opt.fixed_root = true;
  const auto again = write_temp("root2.bvh", humanoid_bvh(f, root, {0, 0, 0}));
  auto kept = import_file(again.string(), f_opt);
  fs::remove(again);
  ASSERT_TRUE(kept.ok()) << kept.error().message();
  EXPECT_EQ(kept->frames[2].bones[0].position, kept->skeleton.rest[0].position);
}

// The same BVH in a world turned by the quarter turn V (V e_k = sign[k] e_axis[k]):
// offsets turned, each channel about or along axis k renamed to axis[k] and
// its values times sign[k] (V R Vᵀ for the rotations), as a Z-up exporter writes it.
std::string world_turned(const std::string& text, std::array<int, 3> axis, std::array<double, 3> sign) {
  std::istringstream in(text);
  std::string line, out;
  std::vector<double> value_sign;
  bool data = false;
  while (std::getline(in, line)) {
    std::istringstream words(line);
    std::string w;
    words >> w;
    if (data && !line.empty()) {
      std::string row;
      double v = 0;
      std::istringstream values(line);
      for (std::size_t i = 0; values >> v; ++i) row += (i ? " " : "") + std::to_string(v * value_sign.at(i));
      out += row + "\n";
      continue;
    }
    const std::string ind = line.substr(0, line.find_first_not_of(' '));
    if (w == "OFFSET") {
      double v[3];
      words >> v[0] >> v[1] >> v[2];
      double r[3] = {0, 0, 0};
      for (int k = 0; k < 3; ++k) r[axis[k]] += sign[k] * v[k];
      out += ind + "OFFSET " + std::to_string(r[0]) + " " + std::to_string(r[1]) + " " +
             std::to_string(r[2]) + "\n";
      continue;
    }
    if (w == "CHANNELS") {
      int n = 0;
      words >> n;
      out += ind + "CHANNELS " + std::to_string(n);
      for (int c = 0; c < n; ++c) {
        std::string ch;
        words >> ch;
        const int k = ch[0] - 'X';
        ch[0] = static_cast<char>('X' + axis[k]);
        value_sign.push_back(sign[k]);
        out += " " + ch;
      }
      out += "\n";
      continue;
    }
    if (w == "Frame") data = true;
    out += line + "\n";
  }
  return out;
}

// docs/format/import.md §3: a body rig whose motion stands along another axis
// (Z-up mocap) is turned to +Y first, so it imports as its Y-up twin does.
TEST(RigGuess, AWorldWhoseUpIsNotYImportsAsItsYUpTwin) {
  const Family f = families()[0];
  const std::string yup = humanoid_bvh(f, {{0, 100, 0}, {3, 101, -2}, {6, 102, -4}}, {0, 30, 60});
  const auto path = write_temp("yup.bvh", yup);
  auto ref = import_file(path.string());
  ASSERT_TRUE(ref.ok()) << ref.error().message();
  EXPECT_EQ(ref->meta_value("up_axis"), "");
  struct Turn {
    const char* up;
    std::array<int, 3> axis;
    std::array<double, 3> sign;
  };
  for (const Turn& t : {Turn{"+Z", {0, 2, 1}, {1, 1, -1}}, Turn{"-Z", {0, 2, 1}, {1, -1, 1}},
                        Turn{"+X", {1, 0, 2}, {-1, 1, 1}}, Turn{"-X", {1, 0, 2}, {1, -1, 1}},
                        Turn{"-Y", {0, 1, 2}, {-1, -1, 1}}}) {
    const auto turned = write_temp("turned.bvh", world_turned(yup, t.axis, t.sign));
    auto clip = import_file(turned.string());
    fs::remove(turned);
    ASSERT_TRUE(clip.ok()) << t.up << ": " << clip.error().message();
    EXPECT_EQ(clip->meta_value("up_axis").rfind(std::string(t.up) + " (", 0), 0u)
        << clip->meta_value("up_axis");
    for (std::size_t k = 0; k < ref->frames.size(); ++k) {
      const auto want = test::joint_positions(*ref, ref->frames[k]);
      const auto got = test::joint_positions(*clip, clip->frames[k]);
      for (std::size_t b = 0; b < want.size(); ++b)
        ASSERT_LT(glm::length(got[b] - want[b]), 0.01f)
            << t.up << " frame " << k << " " << ref->skeleton.bones[b].name;
    }
  }
  fs::remove(path);
}

// Sets joint `name`'s three rotation channels (Zrotation Xrotation Yrotation) to
// `zxy` degrees in every frame of `text`.
std::string with_rotation(const std::string& text, const std::string& name, glm::dvec3 zxy) {
  auto bvh = parse_bvh(text);
  if (!bvh.ok() || bvh->find(name) < 0) return text;
  const std::size_t at = bvh->joints[static_cast<std::size_t>(bvh->find(name))].first_channel;
  const std::size_t head = text.find("Frame Time:");
  std::string out = text.substr(0, text.find('\n', head) + 1);
  std::istringstream in(text.substr(out.size()));
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream values(line);
    std::string v, row;
    for (std::size_t i = 0; values >> v; ++i)
      row += (i ? " " : "") + (i >= at && i < at + 3 ? std::to_string(zxy[static_cast<int>(i - at)]) : v);
    out += row + "\n";
  }
  return out;
}

// docs/format/import.md §3: a rig built facing -Z or +X (its zero pose turned about
// +Y) imports as its twin facing +Z: the rest alignment is made in the rig turned to
// face +Z, so the pelvis, chest and head face the camera as the arms do.
TEST(RigGuess, ARigFacingAnotherWayImportsAsItsTwinFacingPlusZ) {
  const Family f = families()[0];
  std::string text = humanoid_bvh(f, {{0, 100, 0}, {4, 100, 3}, {6, 101, 5}}, {70, 90, 100});
  text = with_rotation(text, f.name(R::Fore, 'R', 0, 0), {10, 0, -80});
  text = with_rotation(text, f.name(R::Head, 0, 0, 0), {5, 15, 40});
  text = with_rotation(text, f.name(R::Chest, 0, 0, 0), {0, 10, -20});
  const auto path = write_temp("facing_z.bvh", text);
  auto ref = import_file(path.string());
  fs::remove(path);
  ASSERT_TRUE(ref.ok()) << ref.error().message();
  struct Turn {
    const char* facing;
    std::array<int, 3> axis;
    std::array<double, 3> sign;
  };
  for (const Turn& t : {Turn{"-Z", {0, 1, 2}, {-1, 1, -1}}, Turn{"+X", {2, 1, 0}, {-1, 1, 1}},
                        Turn{"-X", {2, 1, 0}, {1, 1, -1}}}) {
    const auto turned = write_temp("facing.bvh", world_turned(text, t.axis, t.sign));
    auto clip = import_file(turned.string());
    fs::remove(turned);
    ASSERT_TRUE(clip.ok()) << t.facing << ": " << clip.error().message();
    ASSERT_EQ(clip->frames.size(), ref->frames.size());
    for (std::size_t k = 0; k < ref->frames.size(); ++k) {
      const auto want = test::joint_positions(*ref, ref->frames[k]);
      const auto got = test::joint_positions(*clip, clip->frames[k]);
      for (std::size_t b = 0; b < want.size(); ++b) {
        const auto& wb = ref->frames[k].bones[b];
        const auto& gb = clip->frames[k].bones[b];
        ASSERT_LT(glm::length(got[b] - want[b]), 0.01f)
            << t.facing << " frame " << k << " " << ref->skeleton.bones[b].name;
        ASSERT_LT(glm::length(gb.y_axis - wb.y_axis) + glm::length(gb.z_axis - wb.z_axis), 1e-4f)
            << t.facing << " frame " << k << " " << ref->skeleton.bones[b].name;
      }
    }
  }
}

// docs/format/import.md §3.3: positions that put a bone more than 1 km out (a root
// position of 1e30) are refused at import, at the frame's line.
TEST(RigGuess, ARootPositionOfNonsenseIsRefusedAtItsLine) {
  const Family f = families()[0];
  const std::string text = humanoid_bvh(f, {{0, 100, 0}, {1e30, 100, 0}, {0, 100, 0}}, {0, 0, 0});
  const auto path = write_temp("huge_root.bvh", text);
  auto clip = import_file(path.string());
  fs::remove(path);
  ASSERT_FALSE(clip.ok());
  EXPECT_EQ(clip.error().code, core::ErrorCode::BadValue);
  const std::string head = text.substr(0, text.find("Frame Time:"));
  const auto frame1_line = static_cast<std::uint32_t>(std::count(head.begin(), head.end(), '\n') + 3);
  EXPECT_EQ(clip.error().where.line, frame1_line) << clip.error().message();
  EXPECT_NE(clip.error().message().find("frame 1: its positions put pelvis"), std::string::npos)
      << clip.error().message();
  const auto fine = write_temp("far_root.bvh", humanoid_bvh(f, {{0, 100, 0}, {5000, 100, 0}}, {0, 0}));
  EXPECT_TRUE(import_file(fine.string()).ok());  // 50 m in cm: far, but a place
  fs::remove(fine);
}

// docs/format/import.md §2: joints sharing a name are said, with both lines (a
// map reaches only the first).
TEST(RigGuess, DuplicateJointNamesAreWarnedAtTheirLines) {
  const Family f = families()[0];
  std::string text = humanoid_bvh(f, {{0, 100, 0}}, {0});
  const std::string left = f.name(R::Shin, 'L', 0, 0), right = f.name(R::Shin, 'R', 0, 0);
  const std::size_t at = text.find("JOINT " + right);
  ASSERT_NE(at, std::string::npos);
  text.replace(at + 6, right.size(), left);
  auto line_of = [&](std::size_t pos) { return std::count(text.begin(), text.begin() + pos, '\n') + 1; };
  const auto first = line_of(text.find("JOINT " + left)), second = line_of(at);
  const auto path = write_temp("dup.bvh", text);
  ImportDetails d;
  auto clip = import_file(path.string(), {}, &d);
  fs::remove(path);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  ASSERT_EQ(d.warnings.size(), 1u);
  EXPECT_EQ(d.warnings[0].substr(d.warnings[0].find("dup.bvh:")),
            "dup.bvh:" + std::to_string(second) + ": joint '" + left +
                "' has the name of the joint at line " + std::to_string(first) +
                ": a bone map reaches only the first (rename one to map it)");
}

// docs/format/import.md §2: a frame time written with a few decimals is the common
// rate it rounds (0.016667: 60 fps, not 59999/1000); one too coarse to tell, or
// of no common rate, is the rate as written.
TEST(RigGuess, AFrameTimeRoundedFromACommonRateIsThatRate) {
  const std::string text = humanoid_bvh(families()[0], {{0, 100, 0}, {0, 100, 0}}, {0, 0});
  struct Case {
    const char* time;
    codec::FrameRate rate;
  };
  for (const Case c :
       {Case{"0.016667", {60, 1}}, Case{"0.008333", {120, 1}}, Case{"0.006944", {144, 1}},
        Case{"0.004167", {240, 1}}, Case{"0.033367", {30000, 1001}}, Case{"0.041708", {24000, 1001}},
        Case{"0.0166833", {60000, 1001}}, Case{"0.008333334", {120, 1}}, Case{"0.04", {25, 1}},
        Case{"0.03", {100, 3}}, Case{"0.0123", {10000, 123}}}) {  // the rates as written, exactly
    std::string t = text;
    t.replace(t.find("Frame Time: 0.04"), 16, std::string("Frame Time: ") + c.time);
    const auto path = write_temp("rate.bvh", t);
    auto clip = import_file(path.string());
    fs::remove(path);
    ASSERT_TRUE(clip.ok()) << c.time << ": " << clip.error().message();
    EXPECT_EQ(clip->rate, c.rate) << c.time << ": " << clip->rate.num << "/" << clip->rate.den;
  }
}

TEST(RigGuess, PrintedMapParsesBackToTheSameMap) {
  const Family f = families()[4];  // Biped: names with blanks
  auto bvh = parse_bvh(humanoid_bvh(f, {{0, 100, 0}}, {0}));
  ASSERT_TRUE(bvh.ok()) << bvh.error().message();
  EXPECT_GE(bvh->find("Bip01 L Forearm"), 0);
  auto m = guess_rig_map(*bvh, "biped.bvh");
  ASSERT_TRUE(m.ok()) << m.error().message();
  const std::string text = format_rig_map(*m, {"a comment"});
  EXPECT_NE(text.find("\"Bip01 L Forearm\""), std::string::npos) << text;
  auto back = parse_rig_map(text);
  ASSERT_TRUE(back.ok()) << back.error().message() << "\n" << text;
  EXPECT_EQ(back->name, m->name);
  EXPECT_EQ(as_map(*back), as_map(*m));
  EXPECT_EQ(back->pin_root, m->pin_root);
  EXPECT_EQ(back->root_motion, m->root_motion);
  EXPECT_FALSE(parse_rig_map("bone l_forearm \"Bip01 L Forearm\n").ok());  // unclosed quote
}

TEST(RigGuess, PartialRigsSayWhatIsMissingAndNonHumanoidRigsFail) {
  // Only a left arm below a torso: imports, and the notes name the right arm.
  const std::string arm_only =
      "HIERARCHY\nROOT Hips\n{\n OFFSET 0 100 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation "
      "Xrotation "
      "Yrotation\n JOINT Chest\n {\n  OFFSET 0 30 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "  JOINT LeftArm\n  {\n   OFFSET 18 12 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "   JOINT LeftForeArm\n   {\n    OFFSET 29 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    JOINT LeftHand\n    {\n     OFFSET 26 0 0\n     CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "     End Site\n     {\n      OFFSET 9 0 0\n     }\n    }\n   }\n  }\n }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.04\n0 100 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  auto bvh = parse_bvh(arm_only);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message();
  auto m = guess_rig_map(*bvh, "arm.bvh");
  ASSERT_TRUE(m.ok()) << m.error().message();
  const auto got = as_map(*m);
  EXPECT_EQ(got.at("l_upper_arm"), "LeftArm");
  EXPECT_EQ(got.at("l_forearm"), "LeftForeArm");
  EXPECT_EQ(got.at("l_wrist"), "LeftHand");
  EXPECT_EQ(got.count("r_upper_arm"), 0u);
  std::string notes;
  for (const auto& n : m->notes) notes += n + "\n";
  EXPECT_NE(notes.find("right arm: no right hand"), std::string::npos) << notes;
  EXPECT_NE(notes.find("spine to head"), std::string::npos) << notes;

  // A chain of plain bones: no humanoid chain; the error names each missing chain.
  const std::string bones =
      "HIERARCHY\nROOT Base\n{\n OFFSET 0 0 0\n CHANNELS 3 Zrotation Xrotation Yrotation\n"
      " JOINT Bone1\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "  End Site\n  {\n   OFFSET 0 10 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0\n";
  auto none = guess_rig_map(parse_bvh(bones).value(), "crane.bvh");
  ASSERT_FALSE(none.ok());
  EXPECT_EQ(none.error().code, core::ErrorCode::NotFound);
  const std::string msg = none.error().message();
  for (const char* part : {"no humanoid chain", "left arm", "right arm", "spine to head", "hand", "--map"})
    EXPECT_NE(msg.find(part), std::string::npos) << part << " in " << msg;
  const auto path = write_temp("crane.bvh", bones);
  auto imported = import_file(path.string());
  fs::remove(path);
  ASSERT_FALSE(imported.ok());
  EXPECT_NE(imported.error().message().find("crane.bvh"), std::string::npos);
  EXPECT_NE(imported.error().message().find("no humanoid chain"), std::string::npos);
}

// A BVH from (name, parent, offset) rows, parents first; one frame of zeros.
std::string bvh_from(const std::vector<std::tuple<std::string, std::string, glm::dvec3>>& rows) {
  std::map<std::string, J> joints;
  std::vector<std::string> order;
  for (const auto& [name, parent, offset] : rows) {
    joints[name] = J{name, offset, {}, glm::dvec3(0, 1, 0)};
    order.push_back(name);
  }
  std::function<J(const std::string&)> build = [&](const std::string& n) {
    J j = joints[n];
    for (const auto& [name, parent, offset] : rows)
      if (parent == n) j.kids.push_back(build(name));
    return j;
  };
  std::string out = "HIERARCHY\n";
  std::vector<std::string> written;
  write_joint(build(std::get<0>(rows[0])), 0, true, out, written);
  out += "MOTION\nFrames: 1\nFrame Time: 0.04\n0 0 0 0 0 0";
  for (std::size_t j = 1; j < written.size(); ++j) out += " 0 0 0";
  return out + "\n";
}

// The original CMU BVH rig: hip joints above the thighs, a finger base, one joint per finger.
TEST(RigGuess, CmuOriginalRig) {
  std::vector<std::tuple<std::string, std::string, glm::dvec3>> rows = {
      {"Hips", "", {0, 0, 0}},        {"LowerBack", "Hips", {0, 2, 0}}, {"Spine", "LowerBack", {0, 2, 0}},
      {"Spine1", "Spine", {0, 2, 0}}, {"Neck", "Spine1", {0, 2, 0}},    {"Neck1", "Neck", {0, 1, 0}},
      {"Head", "Neck1", {0, 1, 0}}};
  for (const std::string side : {"Left", "Right"}) {
    const std::string s1 = side.substr(0, 1);
    const double x = side == "Left" ? 1 : -1;
    rows.push_back({s1 + "HipJoint", "Hips", {x, -1, 0}});
    rows.push_back({side + "UpLeg", s1 + "HipJoint", {x, -1, 0}});
    rows.push_back({side + "Leg", side + "UpLeg", {0, -7, 0}});
    rows.push_back({side + "Foot", side + "Leg", {0, -7, 0}});
    rows.push_back({side + "Shoulder", "Spine1", {x, 1, 0}});
    rows.push_back({side + "Arm", side + "Shoulder", {2 * x, 0, 0}});
    rows.push_back({side + "ForeArm", side + "Arm", {5 * x, 0, 0}});
    rows.push_back({side + "Hand", side + "ForeArm", {4 * x, 0, 0}});
    rows.push_back({side + "FingerBase", side + "Hand", {x, 0, 0}});
    rows.push_back({side + "HandIndex1", side + "FingerBase", {x, 0, 0}});
    rows.push_back({s1 + "Thumb", side + "Hand", {x, 0, 1}});
  }
  auto bvh = parse_bvh(bvh_from(rows));
  ASSERT_TRUE(bvh.ok()) << bvh.error().message();
  auto m = guess_rig_map(*bvh, "01_01.bvh");
  ASSERT_TRUE(m.ok()) << m.error().message();
  const std::map<std::string, std::string> want = {{"pelvis", "Hips"},
                                                   {"spine_lower", "LowerBack"},
                                                   {"spine_upper", "Spine"},
                                                   {"chest", "Spine1"},
                                                   {"neck", "Neck"},
                                                   {"head", "Head"},
                                                   {"l_thigh", "LeftUpLeg"},
                                                   {"l_shin", "LeftLeg"},
                                                   {"r_thigh", "RightUpLeg"},
                                                   {"r_shin", "RightLeg"},
                                                   {"l_clavicle", "LeftShoulder"},
                                                   {"l_upper_arm", "LeftArm"},
                                                   {"l_forearm", "LeftForeArm"},
                                                   {"l_wrist", "LeftHand"},
                                                   {"l_index2", "LeftHandIndex1"},
                                                   {"l_thumb2", "LThumb"},
                                                   {"r_clavicle", "RightShoulder"},
                                                   {"r_upper_arm", "RightArm"},
                                                   {"r_forearm", "RightForeArm"},
                                                   {"r_wrist", "RightHand"},
                                                   {"r_index2", "RightHandIndex1"},
                                                   {"r_thumb2", "RThumb"}};
  EXPECT_EQ(as_map(*m), want) << format_rig_map(*m);
}

// A CMU-like rig; `turn` rotates everything above Spine1 in the zero pose by a
// quarter turn about +Y, and the motion turns Spine1 back in every frame (as a
// rig whose zero pose says nothing of its torso's facing, Bandai-Namco's):
// the posed body is the same. `jaw`: the head's only child is a jaw, forward
// and down (SMPL-X), instead of an end site above it.
std::string torso_rig(bool turn, bool jaw, double head_deg = 0) {
  const auto r = [turn](glm::dvec3 v) { return turn ? glm::dvec3(v.z, v.y, -v.x) : v; };  // Ry(+90)
  std::vector<std::tuple<std::string, std::string, glm::dvec3>> rows = {
      {"Hips", "", {0, 0, 0}},        {"LowerBack", "Hips", {0, 2, 0}}, {"Spine", "LowerBack", {0, 2, 0}},
      {"Spine1", "Spine", {0, 2, 0}}, {"Neck", "Spine1", {0, 2, 0}},    {"Head", "Neck", {0, 1, 0}}};
  if (jaw) rows.push_back({"Jaw", "Head", r({0, -0.5, 1})});
  for (const std::string side : {"Left", "Right"}) {
    const double x = side == "Left" ? 1 : -1;
    rows.push_back({side + "UpLeg", "Hips", {x, -1, 0}});
    rows.push_back({side + "Leg", side + "UpLeg", {0, -7, 0}});
    rows.push_back({side + "Foot", side + "Leg", {0, -7, 0}});
    rows.push_back({side + "Shoulder", "Spine1", r({x, 1, 0})});
    rows.push_back({side + "Arm", side + "Shoulder", r({2 * x, 0, 0})});
    rows.push_back({side + "ForeArm", side + "Arm", r({5 * x, 0, 0})});
    rows.push_back({side + "Hand", side + "ForeArm", r({4 * x, 0, 0})});
  }
  std::string text = bvh_from(rows);
  text = text.substr(0, text.find("MOTION"));
  // Joint order as written: depth first, children in row order.
  std::vector<std::string> order;
  std::function<void(const std::string&)> walk = [&](const std::string& n) {
    order.push_back(n);
    for (const auto& [name, parent, offset] : rows)
      if (parent == n) walk(name);
  };
  walk("Hips");
  std::string frame = "0 90 0 0 0 0";
  for (std::size_t j = 1; j < order.size(); ++j)
    frame += order[j] == "Spine1" && turn ? " 0 0 -90"
             : order[j] == "Head"         ? " 0 0 " + std::to_string(head_deg)
                                          : " 0 0 0";
  return text + "MOTION\nFrames: 3\nFrame Time: 0.04\n" + frame + "\n" + frame + "\n" + frame + "\n";
}

glm::vec3 global_axis(const codec::Clip& clip, std::size_t frame, const char* bone, int axis) {
  codec::BoneSet set(clip.skeleton, clip.frames[frame].bones);
  set.to_global();
  const codec::Bone& b = set.bone(static_cast<std::size_t>(clip.skeleton.find(bone)));
  return axis == 0 ? b.x_axis : axis == 1 ? b.y_axis : b.z_axis;
}

TEST(RigGuess, ATorsoTwistedByTheRigsZeroPoseIsTurnedBack) {
  ImportDetails d;
  const auto plain = write_temp("torso_plain.bvh", torso_rig(false, false));
  auto want = import_file(plain.string(), {}, &d);
  ASSERT_TRUE(want.ok()) << want.error().message();
  EXPECT_EQ(want->meta_value("torso_twist"), "");
  for (const auto& w : d.warnings) EXPECT_EQ(w.find("twisted"), std::string::npos) << w;
  const auto turned = write_temp("torso_turned.bvh", torso_rig(true, false));
  auto got = import_file(turned.string(), {}, &d);
  ASSERT_TRUE(got.ok()) << got.error().message();
  EXPECT_EQ(got->meta_value("torso_twist").rfind("chest ", 0), 0u) << got->meta_value("torso_twist");
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_NE(d.warnings.back().find("torso bones are twisted against each other by chest"), std::string::npos)
      << d.warnings.back();
  for (const char* bone : {"pelvis", "spine_lower", "chest", "neck", "head", "l_upper_arm", "r_forearm"})
    for (int axis = 0; axis < 3; ++axis) {
      // The arms point where the source's do; their roll about themselves stays the rig's (import.md §13).
      if (std::string_view(bone).find("arm") != std::string_view::npos && axis != 1) continue;
      const glm::vec3 a = global_axis(*want, 1, bone, axis), b = global_axis(*got, 1, bone, axis);
      EXPECT_GT(glm::dot(a, b), 0.999f) << bone << " axis " << axis;
    }
  // The head's segment up the skull, not toward the jaw.
  const auto jaw = write_temp("torso_jaw.bvh", torso_rig(false, true));
  auto head = import_file(jaw.string(), {}, &d);
  ASSERT_TRUE(head.ok()) << head.error().message();
  EXPECT_GT(glm::dot(global_axis(*head, 1, "head", 1), global_axis(*want, 1, "head", 1)), 0.999f);
  EXPECT_GT(glm::dot(global_axis(*head, 1, "head", 2), global_axis(*want, 1, "head", 2)), 0.999f);
  // A signer who looks aside for the whole clip (70 degrees) is left so.
  const auto aside = write_temp("torso_aside.bvh", torso_rig(false, false, 70));
  auto look = import_file(aside.string(), {}, &d);
  ASSERT_TRUE(look.ok()) << look.error().message();
  EXPECT_EQ(look->meta_value("torso_twist"), "");
  const glm::vec3 face = global_axis(*look, 1, "head", 2);
  EXPECT_NEAR(face.x, std::sin(glm::radians(70.0f)), 0.02f);
  EXPECT_NEAR(face.z, std::cos(glm::radians(70.0f)), 0.02f);
  for (const auto& p : {plain, turned, jaw, aside}) fs::remove(p);
}

TEST(RigGuess, HandOnlyRigTakesItsSideFromTheFileName) {
  // Joint names as ManipNet's, without their built-in map: a wrist root with five fingers.
  std::string h =
      "HIERARCHY\nROOT WRIST\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Yrotation "
      "Xrotation Zrotation\n";
  static const char* kF[5] = {"THUMB", "INDEX", "MIDDLE", "RING", "PINKY"};
  std::size_t channels = 6;
  for (int f = 0; f < 5; ++f) {
    const char* segs[3] = {"MCP", "PIP", "DIP"};
    std::string close;
    for (int s = 0; s < 3; ++s) {
      h += std::string("JOINT ") + kF[f] + "_" + segs[s] + "\n{\nOFFSET " +
           (s ? "0 3 0" : std::to_string(f - 2) + " 9 0") + "\nCHANNELS 3 Yrotation Xrotation Zrotation\n";
      close += "}\n";
      channels += 3;
    }
    h += "End Site\n{\nOFFSET 0 2 0\n}\n" + close;
  }
  h += "}\nMOTION\nFrames: 1\nFrame Time: 0.01\n";
  for (std::size_t c = 0; c < channels; ++c) h += c ? " 0" : "0";
  h += "\n";
  auto bvh = parse_bvh(h);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message();
  auto right = guess_rig_map(*bvh, "take_rightHand.bvh");
  ASSERT_TRUE(right.ok()) << right.error().message();
  EXPECT_EQ(right->name, "auto-hand-right");
  EXPECT_TRUE(right->pin_root);
  const auto got = as_map(*right);
  EXPECT_EQ(got.at("r_wrist"), "WRIST");
  EXPECT_EQ(got.at("r_index2"), "INDEX_MCP");
  EXPECT_EQ(got.at("r_little4"), "PINKY_DIP");
  EXPECT_EQ(got.size(), 16u);
  EXPECT_EQ(guess_rig_map(*bvh, "take.bvh")->name, "auto-hand-left");
}

// The real rigs: the guess finds what the built-in maps were written for.
TEST(RigGuess, RealRigsGuessTheirBuiltInMaps) {
  const char* files[] = {"data/motion/cmu-iclone/002_01.bvh", "data/motion/cmu-iclone/006_09.bvh",
                         "data/motion/manipnet/cup1_leftHand.bvh", "data/motion/manipnet/cup1_rightHand.bvh"};
  int found = 0;
  for (const char* rel : files) {
    const std::string path = signts::test::shared_path(rel);
    if (!fs::exists(path)) continue;
    ++found;
    auto text = core::read_text_file(path);
    ASSERT_TRUE(text.ok());
    auto bvh = parse_bvh(*text);
    ASSERT_TRUE(bvh.ok()) << bvh.error().message();
    std::vector<std::string> names;
    for (const auto& j : bvh->joints) names.push_back(j.name);
    const std::string file = fs::path(path).filename().string();
    auto builtin = builtin_rig_map(names, file);
    ASSERT_TRUE(builtin.ok());
    auto guess = guess_rig_map(*bvh, file);
    ASSERT_TRUE(guess.ok()) << rel << ": " << guess.error().message();
    EXPECT_EQ(as_map(*guess), as_map(*builtin)) << rel << "\n" << format_rig_map(*guess);
    EXPECT_EQ(guess->pin_root, builtin->pin_root) << rel;
  }
  if (found == 0) GTEST_SKIP() << "no shared/data/motion (cmu-iclone, manipnet)";
}

// A chain the guess cannot map (an upper arm named in another script) is a
// warning, not only a note that -v printed: the arm stayed at rest silently.
TEST(RigGuess, AChainLeftUnmappedIsAWarning) {
  const Family f = families()[0];
  std::string text = humanoid_bvh(f, {{0, 100, 0}}, {0});
  const std::string upper = f.name(R::Upper, 'L', 0, 0);
  const std::size_t at = text.find("JOINT " + upper);
  ASSERT_NE(at, std::string::npos);
  text.replace(at + 6, upper.size(), "\xe5\xb7\xa6\xe8\x85\x95");  // 左腕
  const auto path = write_temp("kanji.bvh", text);
  ImportDetails d;
  auto clip = import_file(path.string(), {}, &d);
  fs::remove(path);
  ASSERT_TRUE(clip.ok()) << clip.error().message();
  ASSERT_FALSE(d.warnings.empty());
  EXPECT_NE(d.warnings[0].find("kanji.bvh: rig auto: not mapped: left arm"), std::string::npos)
      << d.warnings[0];
}

// docs/format/import.md §2: an exporter that writes every OFFSET as 0 and the
// bone vectors only in position channels on every joint. Imported as a point
// before (the avatar at its own rest, root motion dropped, tips 1 m off); now
// the frame-0 positions are the offsets, with a warning, and the clip equals
// the one of the same motion written with real offsets.
TEST(RigGuess, ZeroOffsetsWithPositionChannelsTakeTheFirstFramesPositions) {
  const std::string text = humanoid_bvh(families()[0], {{0, 100, 0}, {3, 101, -2}}, {0, 60});
  auto bvh = parse_bvh(text);
  ASSERT_TRUE(bvh.ok());
  std::string zero;
  std::istringstream in(text);
  std::size_t joint = 0;
  bool in_end = false, motion = false;
  std::size_t frame_lines = 0;
  for (std::string line; std::getline(in, line);) {
    const auto word =
        line.substr(line.find_first_not_of(' ') == std::string::npos ? 0 : line.find_first_not_of(' '));
    if (motion && ++frame_lines > 2) {  // "Frames:", "Frame Time:", then the frames
      std::istringstream v(line);
      std::vector<std::string> vals{std::istream_iterator<std::string>(v), {}};
      std::string out;
      for (std::size_t k = 0; k < 6; ++k) out += vals[k] + " ";
      for (std::size_t j = 1; j < bvh->joints.size(); ++j) {
        const glm::dvec3 o = bvh->joints[j].offset;
        out += std::to_string(o.x) + " " + std::to_string(o.y) + " " + std::to_string(o.z) + " ";
        for (std::size_t k = 0; k < 3; ++k) out += vals[6 + 3 * (j - 1) + k] + " ";
      }
      zero += out + "\n";
      continue;
    }
    if (word.rfind("MOTION", 0) == 0) motion = true;
    if (word.rfind("JOINT", 0) == 0 || word.rfind("ROOT", 0) == 0) ++joint;
    if (word.rfind("End Site", 0) == 0) in_end = true;
    if (word.rfind("OFFSET", 0) == 0 && joint > 1 && !in_end)
      line = line.substr(0, line.find("OFFSET")) + "OFFSET 0 0 0";
    if (word.rfind("OFFSET", 0) == 0 && in_end) in_end = false;
    if (word.rfind("CHANNELS 3", 0) == 0)
      line = line.substr(0, line.find("CHANNELS")) +
             "CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation";
    zero += line + "\n";
  }
  const auto a = write_temp("offsets.bvh", text), b = write_temp("zero.bvh", zero);
  ImportDetails da, db;
  auto ca = import_file(a.string(), {}, &da);
  auto cb = import_file(b.string(), {}, &db);
  fs::remove(a);
  fs::remove(b);
  ASSERT_TRUE(ca.ok()) << ca.error().message();
  ASSERT_TRUE(cb.ok()) << cb.error().message();
  ASSERT_FALSE(db.warnings.empty());
  EXPECT_NE(db.warnings.back().find("have OFFSET 0 and position channels"), std::string::npos)
      << db.warnings.back();
  ASSERT_EQ(ca->frames.size(), cb->frames.size());
  for (std::size_t f = 0; f < ca->frames.size(); ++f) {
    const auto pa = test::joint_positions(*ca, ca->frames[f]), pb = test::joint_positions(*cb, cb->frames[f]);
    for (std::size_t k = 0; k < pa.size(); ++k)
      ASSERT_LT(glm::length(pa[k] - pb[k]), 0.05f) << "frame " << f << " bone " << ca->skeleton.bones[k].name;
  }
}

}  // namespace
}  // namespace signts::import
