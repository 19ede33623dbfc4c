# SPDX-License-Identifier: MIT
# SIGNTS_SANITIZE="address;undefined" builds every target with those sanitizers.
if(SIGNTS_SANITIZE)
  string(REPLACE ";" "," _signts_san "${SIGNTS_SANITIZE}")
  add_compile_options(-fsanitize=${_signts_san} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_signts_san})
endif()
