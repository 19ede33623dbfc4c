// SPDX-License-Identifier: MIT
#include "signts/codec/clip.hpp"

namespace signts::codec {

std::string Clip::meta_value(const std::string& key) const {
  for (const auto& [k, v] : meta)
    if (k == key) return v;
  return {};
}

void Clip::set_meta(const std::string& key, const std::string& value) {
  for (auto& [k, v] : meta)
    if (k == key) {
      v = value;
      return;
    }
  meta.emplace_back(key, value);
}

Frame rest_frame(const Skeleton& skeleton) { return Frame{skeleton.rest, kAllGroupsValid}; }

}  // namespace signts::codec
