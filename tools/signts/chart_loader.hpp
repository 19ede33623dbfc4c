// SPDX-License-Identifier: MIT
#pragma once
// Writes a bitrate chart through libsignts-chart.so (chart_plugin.cpp),
// loaded on first use from beside the signts binary (build tree) or from
// ../LIBDIR/signts (installed). The signts binary itself links no cairo.
#include <string>
#include <vector>

#include "signts/core/error.hpp"
#include "signts/report/bitrate_chart.hpp"

namespace signts::tools {

/// The plugin's entry point (C linkage, the same C++ types on both sides:
/// both are built from this tree in one build).
using ChartWriteFn = int (*)(const std::string* path, const std::vector<report::ChartSeries>* series,
                             const report::ChartOptions* options, std::string* error);
inline constexpr const char* kChartEntry = "signts_chart_write_v1";

/// Errors: Io (the chart could not be written), Unsupported (no plugin found,
/// with the places looked at).
core::Result<void> write_chart_with_plugin(const std::string& path,
                                           const std::vector<report::ChartSeries>& series,
                                           const report::ChartOptions& options);

}  // namespace signts::tools
