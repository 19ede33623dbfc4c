# SPDX-License-Identifier: MIT
# INTERFACE target carrying the project's warning flags; link it PRIVATE,
# wrapped in $<BUILD_INTERFACE:...> so it never leaks into an install export.
add_library(signts_warnings INTERFACE)
target_compile_options(signts_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wcast-align
  -Wno-missing-field-initializers)
if(SIGNTS_WERROR)
  target_compile_options(signts_warnings INTERFACE -Werror)
endif()
