# SPDX-License-Identifier: MIT
# SIGNTS_SANITIZE="address;undefined" builds every target with those sanitizers,
# with libstdc++'s assertions on (bounds of operator[], empty optional and the
# like abort instead of reading garbage) and no recovery from any report.
if(SIGNTS_SANITIZE)
  add_compile_definitions(_GLIBCXX_ASSERTIONS)
  string(REPLACE ";" "," _signts_san "${SIGNTS_SANITIZE}")
  add_compile_options(-fsanitize=${_signts_san} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_signts_san})
endif()
