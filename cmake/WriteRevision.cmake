# cmake -DSRC=DIR -DOUT=FILE -P WriteRevision.cmake: FILE defines grantraj::kGitRevision as
# the abbreviated commit of DIR, "-dirty" when tracked files differ from it, "unknown"
# outside a checkout. FILE is rewritten only when that changes (nothing recompiles else).
execute_process(COMMAND git describe --always --dirty --abbrev=12 --exclude=*
  WORKING_DIRECTORY "${SRC}" OUTPUT_VARIABLE rev OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR rev STREQUAL "")
  set(rev "unknown")
endif()
set(text "#pragma once\nnamespace grantraj {\ninline constexpr const char* kGitRevision = \"${rev}\";\n}  // namespace grantraj\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
