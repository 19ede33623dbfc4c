// SPDX-License-Identifier: MIT
// signts-view: the `view` command in its own executable, so that only it
// loads GLFW and libGL (and never OSMesa, which exports the same gl* names).
#include <cstdio>
#include <exception>

#include "cli.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  signts::tools::ignore_sigpipe();
  try {
    return signts::tools::finish_stdout("view", signts::tools::cmd_view(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "signts view: internal error: %s\n", e.what());
    return signts::tools::kExitInternal;
  }
}
