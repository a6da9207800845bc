# The Python module `lamina` (docs/python.md): built into build/<preset>/python, where
# PYTHONPATH finds it, and installed by `cmake --install` into the Python's dist-packages.
file(GLOB lamina_python_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# NO_EXTRAS: no link-time optimisation, which doubled the module's build time for nothing the
# tests could measure.
pybind11_add_module(lamina_python NO_EXTRAS ${lamina_python_sources})
set_target_properties(lamina_python PROPERTIES
  OUTPUT_NAME lamina
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(lamina_python PRIVATE lamina)
target_include_directories(lamina_python PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# Debian's Python reads /usr/lib/python3/dist-packages and, under any other prefix,
# PREFIX/lib/python3.X/dist-packages.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(lamina_python_default_dir lib/python3/dist-packages)
else()
  set(lamina_python_default_dir
      lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/dist-packages)
endif()
set(LAMINA_PYTHON_INSTALL_DIR ${lamina_python_default_dir} CACHE STRING
    "Where cmake --install puts the Python module, relative to the prefix")
install(TARGETS lamina_python LIBRARY DESTINATION ${LAMINA_PYTHON_INSTALL_DIR}
        COMPONENT python)
