// SPDX-License-Identifier: MIT
#pragma once
// One function per subcommand, each in its own cmd_<name>.cpp. argv[0] is
// the command name; they return a documented exit code (tools/common/cli.hpp).
namespace signts::tools {
int cmd_generate(int argc, char** argv);
int cmd_encode(int argc, char** argv);
int cmd_decode(int argc, char** argv);
int cmd_eval(int argc, char** argv);
int cmd_info(int argc, char** argv);
// more commands are declared below by their owners (keep one line each)
int cmd_mux(int argc, char** argv);
int cmd_demux(int argc, char** argv);
int cmd_bitrate(int argc, char** argv);
int cmd_render(int argc, char** argv);  // in signts-render
int cmd_export(int argc, char** argv);
int cmd_import(int argc, char** argv);
int cmd_train(int argc, char** argv);
int cmd_send(int argc, char** argv);
int cmd_receive(int argc, char** argv);
int cmd_relay(int argc, char** argv);
int cmd_view(int argc, char** argv);  // in signts-view
}  // namespace signts::tools
