# The git revision recorded in provenance, read at build time (not configure time), so
# that a binary names the commit it was built from: target grantraj_revision rewrites
# <build>/include/grantraj/revision.hpp when the revision changes (cmake/WriteRevision.cmake).
function(grantraj_revision_target out)
  add_custom_target(grantraj_revision
    BYPRODUCTS "${out}"
    COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${out}
            -P ${PROJECT_SOURCE_DIR}/cmake/WriteRevision.cmake
    COMMENT "" VERBATIM)
endfunction()
