// SPDX-License-Identifier: MIT
#pragma once
// The renderer (OSMesa, FFmpeg) lives in a sibling executable, signts-render,
// so that the TS and codec commands do not pay ~0.15 s of shared-library
// start-up (docs/design/decisions/0007-render-executable.md).
#include <string>
#include <vector>

namespace signts::tools {

/// Path of a program installed beside the running executable.
std::string sibling_path(const std::string& name);
/// Replaces this process by `name ARGS...`; returns only on failure (exit code).
int exec_sibling(const std::string& name, const std::vector<std::string>& args);
/// Runs `name ARGS...` and waits; returns its exit code (kExitInternal if it cannot start).
int run_sibling(const std::string& name, const std::vector<std::string>& args);

}  // namespace signts::tools
