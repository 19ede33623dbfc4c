// SPDX-License-Identifier: MIT
#pragma once
// Where the tests find their data, decided at run time.
//
// ../shared (real captures and motion) is found through SIGNTS_SHARED_DIR: the
// environment variable wins over the path compiled in, so that the suite can be
// run as a fresh clone without ../shared sees it (`make test-no-shared` points it
// at an empty folder). Tests that need shared data skip when it is absent; tests
// that only need some TS use the bundled samples/ instead.
#include <cstdlib>
#include <string>

namespace signts::test {

/// The shared data folder: $SIGNTS_SHARED_DIR, else the compiled-in ../shared.
inline std::string shared_dir() {
  if (const char* e = std::getenv("SIGNTS_SHARED_DIR"); e && *e) return e;
  return SIGNTS_SHARED_DIR;
}

/// `relative` under the shared folder (it may not exist: check before reading).
inline std::string shared_path(const std::string& relative) { return shared_dir() + "/" + relative; }

/// A file bundled in the repository's samples/ folder (always present).
inline std::string sample_path(const std::string& name) {
  return std::string(SIGNTS_SOURCE_DIR) + "/samples/" + name;
}

}  // namespace signts::test
