// SPDX-License-Identifier: MIT
#include "signts/codec/version.hpp"

#ifndef SIGNTS_VERSION
#error "SIGNTS_VERSION comes from project() (codec/CMakeLists.txt)"
#endif

namespace signts::codec {
const char* version_string() { return SIGNTS_VERSION; }
}  // namespace signts::codec
