// SPDX-License-Identifier: MIT
// signts-render: the `render` command in its own executable, so that only it
// loads OSMesa and FFmpeg. `signts render ARGS` runs `signts-render ARGS`.
#include <cstdio>
#include <exception>

#include "cli.hpp"
#include "commands.hpp"

int main(int argc, char** argv) {
  signts::tools::ignore_sigpipe();
  try {
    return signts::tools::finish_stdout("render", signts::tools::cmd_render(argc, argv));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "signts render: internal error: %s\n", e.what());
    return signts::tools::kExitInternal;
  }
}
