// SPDX-License-Identifier: MIT
// A program linked against signts::ts alone (the test report.ts_only_links_no_png_or_cairo
// reads its dynamic section): it analyses a TS and prints each PID's average rate.
#include <cstdio>

#include "signts/ts/bitrate.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s IN.ts\n", argv[0]);
    return 2;
  }
  auto src = signts::ts::FileSource::open(argv[1]);
  if (!src) return std::fprintf(stderr, "%s\n", src.error().message().c_str()), 3;
  auto reader = signts::ts::PacketReader::open(**src);
  if (!reader) return std::fprintf(stderr, "%s\n", reader.error().message().c_str()), 3;
  auto rep = signts::ts::analyze_bitrate(*reader, {});
  if (!rep) return std::fprintf(stderr, "%s\n", rep.error().message().c_str()), 3;
  for (const auto& p : rep->pids) std::printf("0x%04X %.1f kbit/s\n", p.pid, p.avg_bps / 1000);
  return 0;
}
