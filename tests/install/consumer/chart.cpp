// SPDX-License-Identifier: MIT
// Analyses a TS and writes its bitrate chart (PNG or SVG by the extension)
// through signts::report, as `signts bitrate --plot` does.
#include <cstdio>

#include "signts/report/bitrate_chart.hpp"

int main(int argc, char** argv) {
  if (argc != 3) return std::fprintf(stderr, "usage: %s IN.ts CHART.png|CHART.svg\n", argv[0]), 2;
  auto src = signts::ts::FileSource::open(argv[1]);
  if (!src) return std::fprintf(stderr, "%s\n", src.error().message().c_str()), 3;
  auto reader = signts::ts::PacketReader::open(**src);
  if (!reader) return std::fprintf(stderr, "%s\n", reader.error().message().c_str()), 3;
  signts::report::WindowCollector windows;
  auto rep =
      signts::ts::analyze_bitrate(*reader, {}, [&](const signts::ts::WindowSample& w) { windows.add(w); });
  if (!rep) return std::fprintf(stderr, "%s\n", rep.error().message().c_str()), 3;
  const auto series = windows.series(*rep, {});
  if (auto w = signts::report::write_bitrate_chart(argv[2], series); !w)
    return std::fprintf(stderr, "%s\n", w.error().message().c_str()), 4;
  std::printf("%zu series in %s\n", series.size(), argv[2]);
  return 0;
}
