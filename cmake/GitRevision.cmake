# The git revision recorded in provenance; "unknown" outside a checkout.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}"
  OUTPUT_VARIABLE GRANTRAJ_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
  ERROR_QUIET RESULT_VARIABLE _git_rc)
if(NOT _git_rc EQUAL 0 OR GRANTRAJ_GIT_REVISION STREQUAL "")
  set(GRANTRAJ_GIT_REVISION "unknown")
endif()
