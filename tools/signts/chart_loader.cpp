// SPDX-License-Identifier: MIT
#include "chart_loader.hpp"

#include <dlfcn.h>

#include <filesystem>

#ifndef SIGNTS_CHART_PLUGIN_REL
#define SIGNTS_CHART_PLUGIN_REL "../lib/signts"
#endif

namespace signts::tools {

core::Result<void> write_chart_with_plugin(const std::string& path,
                                           const std::vector<report::ChartSeries>& series,
                                           const report::ChartOptions& options) {
  static ChartWriteFn fn = nullptr;
  if (fn == nullptr) {
    std::error_code ec;
    const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
    const std::filesystem::path dir = ec ? std::filesystem::path(".") : self.parent_path();
    const std::string name = "libsignts-chart.so";
    std::string tried, why;
    for (const auto& cand : {dir / name, dir / SIGNTS_CHART_PLUGIN_REL / name}) {
      const std::string p = cand.lexically_normal().string();
      tried += (tried.empty() ? "" : ", ") + p;
      void* h = ::dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (h == nullptr) {
        if (const char* e = ::dlerror(); e != nullptr && std::filesystem::exists(p)) why = e;
        continue;
      }
      fn = reinterpret_cast<ChartWriteFn>(::dlsym(h, kChartEntry));
      if (fn != nullptr) break;
      why = p + " has no " + kChartEntry;
    }
    if (fn == nullptr)
      return core::Error(core::ErrorCode::Unsupported, "charts need libsignts-chart.so (looked at " + tried +
                                                           ")" + (why.empty() ? "" : ": " + why));
  }
  std::string error;
  if (const int rc = fn(&path, &series, &options, &error); rc != 0)
    return core::Error(static_cast<core::ErrorCode>(rc), error);
  return {};
}

}  // namespace signts::tools
