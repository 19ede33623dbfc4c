// SPDX-License-Identifier: MIT
// Guessing a rig map for an unknown humanoid BVH (docs/format/import.md §3.2).
//
// READ ME FIRST: names only propose, the hierarchy decides. Each joint name is
// split into lower-case words (a namespace such as "mixamorig:" dropped; split
// at separators, camelCase and digits), its side marker taken out ("l", "left",
// "r", "right" as a word, or "left"/"right" glued to a word), and the rest
// classified by synonyms into one link (hand, forearm, upper arm, shoulder,
// clavicle, spine, neck, head, thigh, shin, finger). An arm is then a hand with
// a forearm above it and an upper arm above that, all on one side, hanging from
// a joint without a side (the torso); the torso is the path from the pelvis to
// where the arms (or the neck) hang; fingers must hang below their hand.
// "shoulder" is a clavicle in rigs that also name an upper arm (Mixamo, Unity)
// and the upper arm in rigs named by joints (SMPL, Kinect: shoulder, elbow, wrist).
#include <algorithm>
#include <cctype>
#include <optional>
#include <string_view>

#include "signts/import/rig_map.hpp"

namespace signts::import {
namespace {

using core::ErrorCode;

// Hand-only rigs: at most this many hand joints (in file order) are tried, so a
// hostile file of thousands of "hand" joints stays linear-ish.
constexpr int kMaxHandTries = 16;

enum class Side : std::uint8_t { None, Left, Right };
enum class Link : std::uint8_t {
  None,
  Hips,
  Spine,
  Neck,
  Head,
  Clavicle,
  Shoulder,
  UpperArm,
  Forearm,
  Hand,
  Thigh,
  Shin,
  Finger
};

struct JointClass {
  Side side = Side::None;
  Link link = Link::None;
  int finger = -1;   // 0 thumb .. 4 little
  int segment = -1;  // number in the name ("Index2" -> 2), -1 when none
  bool metacarpal = false;
  bool helper = false;  // twist, roll, share bones: they follow, they don't lead
  bool end = false;     // end, nub, tip: a point, not a segment
  bool weak = false;    // a side + "hip" as the thigh (SMPL): only when no joint says thigh
};

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_upper(char c) { return c >= 'A' && c <= 'Z'; }
bool is_lower(char c) { return c >= 'a' && c <= 'z'; }
bool is_alnum(char c) { return is_digit(c) || is_upper(c) || is_lower(c); }

// Lower-case words: split at non-alphanumerics, at lower->Upper, before the last
// capital of a capital run followed by a lower-case letter ("LHand" -> l, hand),
// and between letters and digits. A namespace prefix ("mixamorig:", "a|b|") is dropped.
std::vector<std::string> words_of(std::string_view name) {
  const auto cut = name.find_last_of(":|");
  if (cut != std::string_view::npos) name.remove_prefix(cut + 1);
  std::vector<std::string> out;
  std::string cur;
  auto flush = [&] {
    if (!cur.empty()) out.push_back(cur);
    cur.clear();
  };
  for (std::size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (!is_alnum(c)) {
      flush();
      continue;
    }
    if (!cur.empty()) {
      const char p = name[i - 1];
      const bool next_lower = i + 1 < name.size() && is_lower(name[i + 1]);
      if (is_digit(c) != is_digit(p) || (is_upper(c) && is_lower(p)) ||
          (is_upper(c) && is_upper(p) && next_lower))
        flush();
    }
    cur += static_cast<char>(is_upper(c) ? c + 32 : c);
  }
  flush();
  return out;
}

bool contains(std::string_view s, std::string_view w) { return s.find(w) != std::string_view::npos; }
bool any_of(std::string_view s, std::initializer_list<std::string_view> words) {
  for (const auto w : words)
    if (contains(s, w)) return true;
  return false;
}

// Words a single-letter side may be glued to ("lhand", "rforearm").
bool is_link_word(std::string_view w) {
  static constexpr std::string_view kWords[] = {
      "hand",     "wrist", "arm",    "forearm", "uparm", "loarm", "shldr",  "shoulder", "collar",
      "clavicle", "elbow", "thigh",  "shin",    "leg",   "upleg", "knee",   "hip",      "foot",
      "thumb",    "index", "middle", "mid",     "ring",  "pinky", "little", "finger",   "calf"};
  return std::find(std::begin(kWords), std::end(kWords), w) != std::end(kWords);
}

// Takes the side marker out of `words`.
Side take_side(std::vector<std::string>& words) {
  for (std::size_t i = 0; i < words.size(); ++i) {
    std::string& w = words[i];
    const bool before_digit = i + 1 < words.size() && is_digit(words[i + 1][0]);  // "L5", "T8": vertebrae
    Side s = Side::None;
    if (w == "left" || w == "lft" || ((w == "l" || w == "lt") && !before_digit)) s = Side::Left;
    if (w == "right" || w == "rgt" || ((w == "r" || w == "rt") && !before_digit)) s = Side::Right;
    if (s != Side::None) {
      words.erase(words.begin() + static_cast<std::ptrdiff_t>(i));
      return s;
    }
  }
  for (std::size_t i = 0; i < words.size(); ++i) {
    std::string& w = words[i];
    for (const auto& [mark, side] :
         {std::pair<std::string_view, Side>{"left", Side::Left}, {"right", Side::Right}}) {
      if (w.size() > mark.size() && w.starts_with(mark)) {
        w.erase(0, mark.size());
        return side;
      }
      if (w.size() > mark.size() && w.ends_with(mark)) {
        w.erase(w.size() - mark.size());
        return side;
      }
    }
    // OptiTrack Motive: "LUArm", "LFArm" split as "lu", "arm": side, then u(pper) / f(ore).
    const bool abbrev = w.size() == 2 && (w[0] == 'l' || w[0] == 'r') && (w[1] == 'u' || w[1] == 'f') &&
                        i + 1 < words.size() && (words[i + 1] == "arm" || words[i + 1] == "leg");
    if (abbrev ||
        (w.size() > 1 && (w[0] == 'l' || w[0] == 'r') && is_link_word(std::string_view(w).substr(1)))) {
      const Side s = w[0] == 'l' ? Side::Left : Side::Right;
      w.erase(0, 1);
      return s;
    }
  }
  return Side::None;
}

int finger_of(const std::vector<std::string>& words, int& biped_digit_word) {
  biped_digit_word = -1;
  for (std::size_t i = 0; i < words.size(); ++i) {
    const std::string& w = words[i];
    if (w == "finger" && i + 1 < words.size() && is_digit(words[i + 1][0]) && words[i + 1][0] <= '4') {
      biped_digit_word = static_cast<int>(i + 1);  // 3ds Max Biped: Finger0 thumb .. Finger4 little
      return words[i + 1][0] - '0';
    }
  }
  for (const std::string& w : words) {
    if (any_of(w, {"thumb", "pollex"})) return 0;
    if (any_of(w, {"index", "pointer"})) return 1;
    if (w.starts_with("mid")) return 2;
    if (w.starts_with("ring")) return 3;
    if (any_of(w, {"pinky", "pinkie", "little"})) return 4;
  }
  return -1;
}

Link body_link(const std::string& j, Side side) {
  if (any_of(j, {"forearm", "lowerarm", "loarm", "lowarm", "elbow", "forarm"}) || j == "farm")
    return Link::Forearm;
  if (any_of(j, {"upperarm", "uparm", "shldr", "humerus"}) || j == "uarm") return Link::UpperArm;
  if (any_of(j, {"clavicle", "clav", "collar"})) return Link::Clavicle;
  if (side == Side::None && any_of(j, {"spine", "chest", "abdom", "torso", "waist", "back", "belly", "thorax",
                                       "stomach", "lumbar", "thoracic"}))
    return Link::Spine;
  if (contains(j, "shoulder")) return Link::Shoulder;
  if (contains(j, "arm")) return Link::UpperArm;
  if (any_of(j, {"hand", "wrist", "palm"})) return Link::Hand;
  if (any_of(j, {"thigh", "upleg", "upperleg", "femur"})) return Link::Thigh;
  if (any_of(j, {"shin", "calf", "knee", "lowerleg", "loleg", "leg", "tibia"})) return Link::Shin;
  if (side != Side::None && contains(j, "hip")) return Link::Thigh;  // SMPL, Kinect: L_Hip, HipLeft
  if (side == Side::None && any_of(j, {"head", "skull"})) return Link::Head;
  if (side == Side::None && contains(j, "neck")) return Link::Neck;
  if (side == Side::None && any_of(j, {"hip", "pelvis"})) return Link::Hips;
  return Link::None;
}

JointClass classify(std::string_view name) {
  JointClass c;
  auto words = words_of(name);
  if (!words.empty() && words[0] == "bip")
    words.erase(words.begin(), words.begin() + (words.size() > 1 ? 2 : 1));
  c.side = take_side(words);
  std::string letters;
  for (const auto& w : words)
    if (!is_digit(w[0])) letters += w;
  for (const auto& w : words)
    c.end = c.end || w == "end" || w == "nub" || w == "tip" || w == "top" || w == "site" || w == "effector";
  c.helper = any_of(letters, {"twist", "roll", "share", "helper", "corrective", "ctrl", "control", "pole",
                              "target", "aux"}) ||
             std::find(words.begin(), words.end(), "ik") != words.end();
  int biped_digit = -1;
  const bool toe = any_of(letters, {"toe", "foot", "ball"});
  if (const int f = toe ? -1 : finger_of(words, biped_digit); f >= 0) {
    c.link = Link::Finger;
    c.finger = f;
    for (std::size_t i = 0; i < words.size(); ++i) {
      const std::string& w = words[i];
      if (!is_digit(w[0])) continue;
      if (static_cast<int>(i) == biped_digit)
        c.segment = w.size() > 1 ? std::stoi(w.substr(1, 3)) : -1;
      else
        c.segment = std::stoi(w.substr(0, 3));
    }
    c.metacarpal = any_of(letters, {"metacarpal", "carpal", "meta", "cmc"}) || c.segment == 0;
    return c;
  }
  c.link = body_link(letters, c.side);
  c.weak = c.link == Link::Thigh && !any_of(letters, {"thigh", "upleg", "upperleg", "femur"});
  return c;
}

struct Rig {
  const BvhData& bvh;
  std::vector<JointClass> cls;
  std::vector<int> depth;

  int parent(int j) const { return bvh.joints[static_cast<std::size_t>(j)].parent; }
  const JointClass& at(int j) const { return cls[static_cast<std::size_t>(j)]; }
  const std::string& name(int j) const { return bvh.joints[static_cast<std::size_t>(j)].name; }
  int size() const { return static_cast<int>(bvh.joints.size()); }
  bool is_ancestor(int a, int b) const {  // a strictly above b
    for (int p = parent(b); p >= 0; p = parent(p))
      if (p == a) return true;
    return false;
  }
  bool is_leaf(int j) const {
    for (int c = j + 1; c < size(); ++c)
      if (parent(c) == j) return false;
    return true;
  }
  // Shallowest joint (then first in file order) that passes `ok`, or -1.
  template <class Pred>
  int shallowest(Pred ok) const {
    int best = -1;
    for (int j = 0; j < size(); ++j)
      if (ok(j) && (best < 0 || depth[static_cast<std::size_t>(j)] < depth[static_cast<std::size_t>(best)]))
        best = j;
    return best;
  }
};

std::string side_name(Side s) { return s == Side::Left ? "left" : "right"; }
std::string q(const Rig& rig, int j) { return "'" + rig.name(j) + "'"; }

struct Arm {
  int hand = -1, forearm = -1, upper = -1, clavicle = -1, attach = -1;
  std::string problem;  // empty when the chain is complete
};

Arm find_arm(const Rig& rig, Side side) {
  Arm a;
  const std::string label = side_name(side) + " arm: ";
  a.hand = rig.shallowest([&](int j) {
    const auto& c = rig.at(j);
    return c.side == side && c.link == Link::Hand && !c.helper && !c.end;
  });
  if (a.hand < 0) {
    a.problem = label + "no " + side_name(side) + " hand or wrist joint";
    return a;
  }
  std::vector<int> above;  // the hand's ancestors on the same side, nearest first
  int p = rig.parent(a.hand);
  for (; p >= 0 && rig.at(p).side == side; p = rig.parent(p))
    if (!rig.at(p).helper && !rig.at(p).end) above.push_back(p);
  a.attach = p;
  auto first_of = [&](std::size_t from, std::initializer_list<Link> links) -> std::size_t {
    for (std::size_t i = from; i < above.size(); ++i)
      if (std::find(links.begin(), links.end(), rig.at(above[i]).link) != links.end()) return i;
    return above.size();
  };
  const std::size_t f = first_of(0, {Link::Forearm});
  if (f == above.size()) {
    a.problem = label + "no forearm (forearm, lowerarm, elbow) above hand " + q(rig, a.hand);
    return a;
  }
  a.forearm = above[f];
  std::size_t u = first_of(f + 1, {Link::UpperArm});
  if (u == above.size()) u = first_of(f + 1, {Link::Shoulder});
  if (u == above.size()) {
    a.problem = label + "no upper arm (upperarm, arm, shoulder) above forearm " + q(rig, a.forearm);
    return a;
  }
  a.upper = above[u];
  const std::size_t c = first_of(u + 1, {Link::Clavicle, Link::Shoulder});
  if (c < above.size()) a.clavicle = above[c];
  if (a.attach < 0) a.problem = label + "the arm hangs from no torso joint (the root has a side)";
  return a;
}

// Joints of one finger under `hand`, parent to child, tips dropped.
std::vector<int> finger_chain(const Rig& rig, int hand, int finger) {
  std::vector<int> chain;
  for (int j = hand + 1; j < rig.size(); ++j) {
    const auto& c = rig.at(j);
    if (c.link != Link::Finger || c.finger != finger || c.helper || c.end || !rig.is_ancestor(hand, j))
      continue;
    if (!chain.empty() && !rig.is_ancestor(chain.back(), j)) continue;  // a second branch
    chain.push_back(j);
  }
  // Mixamo-style "Index1..Index4": a fourth joint that is a leaf marks the tip.
  if (chain.size() >= 4 && !rig.at(chain.front()).metacarpal && rig.is_leaf(chain.back())) {
    const auto& site = rig.bvh.joints[static_cast<std::size_t>(chain.back())].end_site;
    bool numbered = rig.at(chain.front()).segment == 1;
    for (std::size_t i = 1; i < chain.size(); ++i)
      numbered = numbered && rig.at(chain[i]).segment == rig.at(chain[i - 1]).segment + 1;
    const bool no_site = !site || (site->x == 0 && site->y == 0 && site->z == 0);
    if (numbered || no_site) chain.pop_back();
  }
  if (chain.size() > 4) chain.erase(chain.begin(), chain.end() - 4);
  return chain;
}

// Maps the fingers under `hand`; returns how many fingers were found.
int add_fingers(const Rig& rig, int hand, const std::string& p, RigMap& m) {
  static const char* const kOurs[5] = {"thumb", "index", "middle", "ring", "little"};
  int found = 0;
  std::string missing;
  for (int f = 0; f < 5; ++f) {
    const auto chain = finger_chain(rig, hand, f);
    if (chain.empty()) missing += std::string(missing.empty() ? "" : ", ") + kOurs[f];
    found += !chain.empty();
    // Three or four joints end at our distal bone (4); one or two start at the proximal bone (2).
    const std::size_t first = chain.size() >= 3 ? 5 - chain.size() : 2;
    for (std::size_t i = 0; i < chain.size(); ++i)
      m.entries.push_back({p + kOurs[f] + std::to_string(first + i), rig.name(chain[i]), {}});
  }
  if (!missing.empty()) m.notes.push_back("hand " + q(rig, hand) + ": no " + missing + " finger joints");
  return found;
}

void add(const Rig& rig, RigMap& m, const std::string& bone, int j) {
  if (j >= 0) m.entries.push_back({bone, rig.name(j), {}});
}

int lowest_common_ancestor(const Rig& rig, int a, int b) {
  for (int x = a; x >= 0; x = rig.parent(x))
    if (x == b || rig.is_ancestor(x, b)) return x;
  return -1;
}

// Pelvis, spine, neck, head below `top` (where the arms or the neck hang); returns false without a torso.
bool add_torso(const Rig& rig, int top, RigMap& m) {
  const int head = rig.shallowest([&](int j) {
    const auto& c = rig.at(j);
    return c.link == Link::Head && !c.end && !c.helper && (top < 0 || j == top || rig.is_ancestor(top, j));
  });
  auto neck_ok = [&](bool helpers) {
    return [&rig, head, top, helpers](int j) {
      const auto& c = rig.at(j);
      return c.link == Link::Neck && !c.end && (helpers || !c.helper) &&
             (head < 0 || rig.is_ancestor(j, head)) && (top < 0 || rig.is_ancestor(top, j));
    };
  };
  int neck = rig.shallowest(neck_ok(false));
  if (neck < 0) neck = rig.shallowest(neck_ok(true));
  if (top < 0) top = neck >= 0 ? rig.parent(neck) : head >= 0 ? rig.parent(head) : -1;
  if (top < 0) return false;
  std::vector<int> path;  // root .. top
  for (int j = top; j >= 0; j = rig.parent(j)) path.insert(path.begin(), j);
  std::size_t pelvis = 0;
  for (std::size_t i = 0; i < path.size(); ++i)
    if (rig.at(path[i]).link == Link::Hips && rig.at(path[i]).side == Side::None) pelvis = i;
  std::vector<int> spine;
  for (std::size_t i = pelvis + 1; i < path.size(); ++i)
    if (!rig.at(path[i]).helper) spine.push_back(path[i]);
  add(rig, m, "pelvis", path[pelvis]);
  const std::size_t k = spine.size();
  if (k >= 1) add(rig, m, "spine_lower", spine[0]);
  if (k >= 3) add(rig, m, "spine_upper", spine[k / 2]);
  if (k >= 2) add(rig, m, "chest", spine[k - 1]);
  add(rig, m, "neck", neck);
  add(rig, m, "head", head);
  if (head < 0) m.notes.push_back("spine to head: no head joint");
  for (const Side s : {Side::Left, Side::Right}) {
    auto thigh_ok = [&](bool weak) {
      return [&, weak](int j) {
        const auto& c = rig.at(j);
        return c.side == s && c.link == Link::Thigh && c.weak == weak && !c.helper && !c.end &&
               rig.is_ancestor(path[pelvis], j);
      };
    };
    int thigh = rig.shallowest(thigh_ok(false));
    if (thigh < 0) thigh = rig.shallowest(thigh_ok(true));
    const int shin = thigh < 0 ? -1 : rig.shallowest([&](int j) {
      const auto& c = rig.at(j);
      return c.side == s && c.link == Link::Shin && !c.helper && !c.end && rig.is_ancestor(thigh, j);
    });
    const std::string p = s == Side::Left ? "l_" : "r_";
    add(rig, m, p + "thigh", thigh);
    add(rig, m, p + "shin", shin);
    if (thigh < 0)
      m.notes.push_back(side_name(s) + " leg: no thigh (thigh, upleg, upperleg, hip) below the pelvis");
  }
  return true;
}

bool hint_says_right(std::string_view hint) {
  std::string lower(hint);
  for (char& c : lower) c = static_cast<char>(is_upper(c) ? c + 32 : c);
  return contains(lower, "right");
}

// The hand joint with the most fingers (two or more) below it, as a hand-only rig.
std::optional<RigMap> guess_hand_rig(const Rig& rig, std::string_view hint) {
  std::optional<RigMap> best;
  int best_fingers = 1, tried = 0;
  for (int j = 0; j < rig.size() && tried < kMaxHandTries; ++j) {
    const auto& c = rig.at(j);
    if (c.link != Link::Hand || c.helper || c.end) continue;
    ++tried;
    const bool right = c.side == Side::Right || (c.side == Side::None && hint_says_right(hint));
    RigMap h;
    h.name = right ? "auto-hand-right" : "auto-hand-left";
    const std::string p = right ? "r_" : "l_";
    h.entries.push_back({p + "wrist", rig.name(j), {}});
    const int n = add_fingers(rig, j, p, h);
    if (n > best_fingers) {
      best_fingers = n;
      best = std::move(h);
    }
  }
  if (best) {
    best->pin_root = true;
    best->root_motion = false;
    best->notes.push_back("arms: none found, a hand-only rig (the wrist keeps our rest orientation)");
  }
  return best;
}

// Torso, arms and fingers; nullopt when the rig has no torso (no arm, neck or head).
std::optional<RigMap> guess_body_rig(const Rig& rig) {
  const Arm arms[2] = {find_arm(rig, Side::Left), find_arm(rig, Side::Right)};
  RigMap m;
  m.name = "auto";
  int top = -1;
  for (const Arm& a : arms) {
    if (!a.problem.empty())
      m.notes.push_back(a.problem);
    else
      top = top < 0 ? a.attach : lowest_common_ancestor(rig, top, a.attach);
  }
  const bool has_neck_or_head = rig.shallowest([&](int j) {
    return rig.at(j).link == Link::Head || rig.at(j).link == Link::Neck;
  }) >= 0;
  if ((top < 0 && !has_neck_or_head) || !add_torso(rig, top, m)) return std::nullopt;
  for (int s = 0; s < 2; ++s) {
    const Arm& a = arms[s];
    if (!a.problem.empty()) continue;
    const std::string p = s == 0 ? "l_" : "r_";
    add(rig, m, p + "clavicle", a.clavicle);
    add(rig, m, p + "upper_arm", a.upper);
    add(rig, m, p + "forearm", a.forearm);
    add(rig, m, p + "wrist", a.hand);
    add_fingers(rig, a.hand, p, m);
  }
  return m;
}

}  // namespace

core::Result<RigMap> guess_rig_map(const BvhData& bvh, std::string_view hint) {
  if (bvh.joints.empty())
    return core::Error(ErrorCode::NotFound, "no humanoid chain found: the rig has no joints");
  Rig rig{bvh, {}, {}};
  for (std::size_t j = 0; j < bvh.joints.size(); ++j) {
    rig.cls.push_back(classify(bvh.joints[j].name));
    const int p = bvh.joints[j].parent;
    rig.depth.push_back(p < 0 ? 0 : rig.depth[static_cast<std::size_t>(p)] + 1);
  }
  if (auto body = guess_body_rig(rig)) return std::move(*body);
  if (auto hand = guess_hand_rig(rig, hint)) return std::move(*hand);
  std::string text = "no humanoid chain found in this rig (root '" + bvh.joints[0].name + "', " +
                     std::to_string(bvh.joints.size()) + " joints): ";
  for (const Side s : {Side::Left, Side::Right}) text += find_arm(rig, s).problem + "; ";
  text +=
      "spine to head: no neck or head joint; hand: no hand or wrist joint with two or more fingers "
      "(thumb, index, middle, ring, pinky) below it. Give a map with --map FILE (docs/format/import.md §3.1)";
  return core::Error(ErrorCode::NotFound, text);
}

}  // namespace signts::import
