# SPDX-License-Identifier: MIT
# cmake -DSIGNTS_BIN=... -DHELP2MAN=... -DOUT=signts.1 -P signts_manpage.cmake
# Writes the signts(1) man page from the --help texts: help2man formats
# `signts --help` and `signts --version`, and every command's own --help goes
# into a COMMANDS section, verbatim.
execute_process(COMMAND ${SIGNTS_BIN} --help OUTPUT_VARIABLE top RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "signts --help failed (${rc})")
endif()
string(REGEX MATCH "Commands:\n(.*)\n\n" block "${top}")
string(REGEX MATCHALL "\n  ([a-z-]+)" lines "\n${CMAKE_MATCH_1}")
set(include_text "[COMMANDS]\n")
foreach(line IN LISTS lines)
  string(STRIP "${line}" cmd)
  execute_process(COMMAND ${SIGNTS_BIN} ${cmd} --help OUTPUT_VARIABLE text ERROR_VARIABLE err
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "signts ${cmd} --help failed (${rc}): ${err}")
  endif()
  # roff: escape backslashes, keep lines that start with '.' or "'" literal.
  string(REPLACE "\\" "\\e" text "${text}")
  set(text "\n${text}")
  string(REPLACE "\n." "\n\\&." text "${text}")
  string(REPLACE "\n'" "\n\\&'" text "${text}")
  string(APPEND include_text ".SS ${cmd}\n.nf\n${text}\n.fi\n")
endforeach()
file(WRITE ${OUT}.include "${include_text}")
execute_process(COMMAND ${HELP2MAN} --no-info --no-discard-stderr --section=1
                        "--name=sign-language avatar motion in MPEG-2 transport streams"
                        --include=${OUT}.include --output=${OUT} ${SIGNTS_BIN}
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "help2man failed (${rc}): ${err}")
endif()
