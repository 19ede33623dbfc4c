// SPDX-License-Identifier: MIT
// libsignts-chart.so: the chart writer of `signts bitrate --plot`, loaded
// with dlopen only when a chart is asked for, so that the signts binary links
// neither cairo nor the X11/fontconfig/freetype libraries behind it and
// starts as fast as decision 0007 says (chart_loader.cpp).
#include <string>
#include <vector>

#include "chart_loader.hpp"
#include "signts/report/bitrate_chart.hpp"

extern "C" __attribute__((visibility("default"))) int signts_chart_write_v1(
    const std::string* path, const std::vector<signts::report::ChartSeries>* series,
    const signts::report::ChartOptions* options, std::string* error) {
  auto r = signts::report::write_bitrate_chart(*path, *series, *options);
  if (r) return 0;
  *error = r.error().message();
  return static_cast<int>(r.error().code) == 0 ? 1 : static_cast<int>(r.error().code);
}
