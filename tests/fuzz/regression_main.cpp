// SPDX-License-Identifier: MIT
// Replays corpus files through one fuzz target without libFuzzer (the idea of
// zstd's regression_driver.c). Arguments are files or directories (every
// regular file inside, in name order). Exits 1 when no file was found, so an
// empty or misplaced corpus fails the test instead of passing it; a crash or
// a failed FUZZ_CHECK aborts the process.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_target.hpp"

namespace fs = std::filesystem;

namespace {
std::vector<fs::path> collect(int argc, char** argv) {
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    const fs::path p(argv[i]);
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file()) files.push_back(e.path());
    } else if (fs::is_regular_file(p)) {
      files.push_back(p);
    } else {
      std::fprintf(stderr, "replay: %s: no such file or directory\n", argv[i]);
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}
}  // namespace

int main(int argc, char** argv) {
  const auto files = collect(argc, argv);
  if (files.empty()) {
    std::fprintf(stderr, "replay: no corpus files given\n");
    return 1;
  }
  std::size_t total = 0;
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "replay: %s: cannot read\n", f.c_str());
      return 1;
    }
    const std::vector<char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    // A heap copy of exactly the file's size, so that a read past the end is
    // caught by ASan in the sanitizer build (as libFuzzer does).
    std::vector<std::uint8_t> data(buf.begin(), buf.end());
    static const std::uint8_t kEmpty = 0;
    LLVMFuzzerTestOneInput(data.empty() ? &kEmpty : data.data(), data.size());
    total += data.size();
  }
  std::printf("replay: %zu files, %zu bytes, no crash\n", files.size(), total);
  return 0;
}
