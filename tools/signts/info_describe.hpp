// SPDX-License-Identifier: MIT
#pragma once
// File-type detection and description behind `signts info`.
#include <cstdint>
#include <string>
#include <vector>

#include "json_out.hpp"
#include "signts/core/result.hpp"

namespace signts::tools {

struct Description {
  std::string summary;               ///< one line: "BAF clip, 250 frames at 25/1 fps (10.000 s)"
  std::vector<std::string> details;  ///< indented lines
  Json json;                         ///< the same, machine-readable ("type" first)
};

/// Detects the file type from its content and describes it. Unknown content
/// is an error (Unsupported) naming the first bytes.
core::Result<Description> describe_file(const std::string& path, const std::vector<std::uint8_t>& bytes);

}  // namespace signts::tools
