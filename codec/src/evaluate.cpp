// SPDX-License-Identifier: MIT
#include "signts/codec/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <glm/geometric.hpp>
#include <glm/mat3x3.hpp>

#include "signts/codec/bone_set.hpp"
#include "signts/codec/rotation.hpp"

namespace signts::codec {
namespace {

struct Samples {
  std::vector<double> orient, end, tip, shell, face;
};

ErrorStats summarize(std::vector<double>& v) {
  ErrorStats s;
  s.samples = v.size();
  if (v.empty()) return s;
  double sq = 0;
  for (double x : v) {
    sq += x * x;
    s.max = std::max(s.max, x);
  }
  s.rms = std::sqrt(sq / static_cast<double>(v.size()));
  const auto k = static_cast<std::size_t>(std::ceil(0.99 * static_cast<double>(v.size()))) - 1;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  s.p99 = v[k];
  return s;
}

GroupErrors summarize(Samples& s) {
  return {summarize(s.orient), summarize(s.end), summarize(s.tip), summarize(s.shell), summarize(s.face)};
}

glm::quat rotation(const Bone& b) { return quat_from_matrix(glm::mat3(b.x_axis, b.y_axis, b.z_axis)); }
double dist(glm::vec3 a, glm::vec3 b) { return static_cast<double>(glm::length(a - b)); }

void compare_bone(const Bone& a, const Bone& b, bool tip, bool face, Samples& s) {
  s.orient.push_back(angle_between_deg(rotation(a), rotation(b)));
  const glm::vec3 ea = a.position + a.length * a.y_axis, eb = b.position + b.length * b.y_axis;
  s.end.push_back(dist(ea, eb));
  if (tip) s.tip.push_back(dist(ea, eb));
  const double shell =
      std::max({dist(a.position + kShellDistanceMm * a.x_axis, b.position + kShellDistanceMm * b.x_axis),
                dist(a.position + kShellDistanceMm * a.y_axis, b.position + kShellDistanceMm * b.y_axis),
                dist(a.position + kShellDistanceMm * a.z_axis, b.position + kShellDistanceMm * b.z_axis)});
  s.shell.push_back(shell);
  if (face) s.face.push_back(dist(a.position, b.position));
}

void append(std::vector<double>& to, const std::vector<double>& from) {
  to.insert(to.end(), from.begin(), from.end());
}

}  // namespace

ErrorReport compare_clips(const Clip& original, const Clip& decoded) {
  std::array<Samples, kGroupCount> per_group;
  std::array<bool, kBoneCount> is_tip{};
  for (std::size_t b : fingertip_bones()) is_tip[b] = true;
  const std::size_t n = std::min(original.frames.size(), decoded.frames.size());
  ErrorReport report;
  for (std::size_t f = 0; f < n; ++f) {
    const Frame& fo = original.frames[f];
    if (fo.valid == 0) continue;
    BoneSet a(original.skeleton, fo.bones), b(original.skeleton, decoded.frames[f].bones);
    a.to_global();
    b.to_global();
    for (std::size_t bone = 0; bone < kBoneCount; ++bone) {
      const Group g = original.skeleton.bones[bone].group;
      if (!fo.group_valid(g)) continue;
      compare_bone(a.bone(bone), b.bone(bone), is_tip[bone], g == Group::Face,
                   per_group[static_cast<std::size_t>(g)]);
    }
    ++report.frames_compared;
  }
  Samples all;
  for (auto& s : per_group) {
    append(all.orient, s.orient);
    append(all.end, s.end);
    append(all.tip, s.tip);
    append(all.shell, s.shell);
    append(all.face, s.face);
  }
  for (std::size_t g = 0; g < kGroupCount; ++g) report.groups[g] = summarize(per_group[g]);
  report.overall = summarize(all);
  return report;
}

std::array<MotionActivity, kGroupCount> measure_activity(const Clip& clip) {
  std::array<MotionActivity, kGroupCount> out{};
  std::array<double, kGroupCount> step2{}, accel2{};
  std::array<std::size_t, kGroupCount> steps{};
  std::array<glm::vec3, kBoneCount> p1{}, p2{};  // end points one and two frames back
  std::array<int, kGroupCount> run{};            // valid frames in a row, up to 3
  for (const Frame& f : clip.frames) {
    if (f.bones.size() != kBoneCount) {
      run.fill(0);
      continue;
    }
    BoneSet set(clip.skeleton, f.bones);
    set.to_global();
    for (std::size_t g = 0; g < kGroupCount; ++g) {
      const auto group = static_cast<Group>(g);
      if (!f.group_valid(group)) {
        run[g] = 0;
        continue;
      }
      run[g] = std::min(run[g] + 1, 3);
      const GroupRange r = group_range(group);
      for (std::size_t b = r.first; b < r.first + r.count; ++b) {
        const Bone& bone = set.bone(b);
        // A face point is its position (face_mm); any other bone its end point (end_mm).
        const glm::vec3 e = group == Group::Face ? bone.position : bone.position + bone.length * bone.y_axis;
        if (run[g] >= 2) {
          step2[g] += static_cast<double>(glm::dot(e - p1[b], e - p1[b]));
          ++steps[g];
        }
        if (run[g] >= 3) {
          const glm::vec3 a = e - 2.0f * p1[b] + p2[b];
          accel2[g] += static_cast<double>(glm::dot(a, a));
          ++out[g].samples;
        }
        p2[b] = p1[b];
        p1[b] = e;
      }
    }
  }
  for (std::size_t g = 0; g < kGroupCount; ++g) {
    if (steps[g] > 0) out[g].step_mm_rms = std::sqrt(step2[g] / static_cast<double>(steps[g]));
    if (out[g].samples > 0) out[g].accel_mm_rms = std::sqrt(accel2[g] / static_cast<double>(out[g].samples));
  }
  return out;
}

RateStats es_rate(const std::vector<std::size_t>& unit_bytes, const std::vector<std::size_t>& first_frame,
                  FrameRate rate, std::size_t frames) {
  RateStats r;
  for (std::size_t b : unit_bytes) r.bytes += b;
  if (frames == 0 || !rate.valid()) return r;
  const double seconds = static_cast<double>(frames) / rate.fps();
  r.kbps_mean = static_cast<double>(r.bytes) * 8.0 / seconds / 1000.0;
  // Each unit's bytes are spread evenly over the frames it carries (a v3 group
  // over its 8 frames), then the largest sum over any window of round(fps) frames.
  std::vector<double> per_frame(frames, 0.0);
  for (std::size_t i = 0; i < unit_bytes.size() && i < first_frame.size(); ++i) {
    const std::size_t begin = std::min(first_frame[i], frames - 1);
    const std::size_t end =
        std::clamp(i + 1 < first_frame.size() ? first_frame[i + 1] : frames, begin + 1, frames);
    const double share = static_cast<double>(unit_bytes[i]) / static_cast<double>(end - begin);
    for (std::size_t f = begin; f < end; ++f) per_frame[f] += share;
  }
  const auto window = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(rate.fps())));
  double sum = 0, best = 0;
  for (std::size_t i = 0; i < frames; ++i) {
    sum += per_frame[i];
    if (i >= window) sum -= per_frame[i - window];
    best = std::max(best, sum);
  }
  // A clip shorter than one second: scale its bytes to a one-second rate.
  const double window_s = static_cast<double>(std::min(window, frames)) / rate.fps();
  r.kbps_peak = static_cast<double>(best) * 8.0 / window_s / 1000.0;
  return r;
}

}  // namespace signts::codec
