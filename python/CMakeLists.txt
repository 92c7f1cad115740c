# The Python module `grantraj` (pybind11) over libgrantraj, for Debian's python3.
# Built into ${PROJECT_BINARY_DIR}/python (importable with PYTHONPATH set there) and
# installed by `cmake --install BUILD --component python` where that Python finds it.
pybind11_add_module(grantraj_python MODULE
  src/module.cpp
  src/arrays.cpp
  src/bind_document.cpp
  src/bind_trajectory.cpp
  src/memory_trajectory.cpp
  src/bind_unshear.cpp
  src/bind_msd.cpp
  src/bind_velocity.cpp
  src/bind_kinetic_theory.cpp
  src/bind_field.cpp
  src/bind_steinhardt.cpp
  src/bind_equilibration.cpp)
target_link_libraries(grantraj_python PRIVATE grantraj::grantraj grantraj_warnings)
set_target_properties(grantraj_python PROPERTIES OUTPUT_NAME grantraj
  LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/python")

# Debian's site directory under the prefix: /usr/local/lib/python3.11/dist-packages.
set(GRANTRAJ_PYTHON_INSTALL_DIR
  "lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages"
  CACHE STRING "where `cmake --install` puts the Python module, relative to the prefix")
install(TARGETS grantraj_python LIBRARY DESTINATION "${GRANTRAJ_PYTHON_INSTALL_DIR}" COMPONENT python)
