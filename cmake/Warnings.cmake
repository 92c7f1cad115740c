# Strict warnings for our own targets only (never leaked to consumers).
add_library(grantraj_warnings INTERFACE)
if(PROJECT_IS_TOP_LEVEL)
  target_compile_options(grantraj_warnings INTERFACE
    $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion
      -Wno-sign-conversion -Wnon-virtual-dtor -Wold-style-cast -Wcast-align -Woverloaded-virtual
      -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough>
    # gcc 12 false positive on std::string concatenation (GCC bug 105329).
    $<$<COMPILE_LANG_AND_ID:CXX,GNU>:-Wno-restrict>)
endif()
