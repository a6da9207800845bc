cmake_minimum_required(VERSION 3.22)
project(lamina VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(LAMINA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LAMINA_TESTS "Build the test suite" ON)
option(LAMINA_BENCH "Build the benchmarks" ON)
# The Python module (python/) is a shared library that links the static modules, so they are
# compiled position-independent when it is built. It is not built under the sanitizers: a
# module built with AddressSanitizer cannot load into a Python that was not.
include(CMakeDependentOption)
cmake_dependent_option(LAMINA_PYTHON "Build the Python module and its tests" ON
                       "NOT LAMINA_SANITIZE" OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(PNG REQUIRED)
find_package(Threads REQUIRED)
find_package(CGAL REQUIRED)
if(LAMINA_PYTHON)
  # Debian's numpy, pytest and pybind11 are for /usr/bin/python3: that interpreter is used
  # unless Python3_EXECUTABLE names another (a python3 earlier on PATH may lack them).
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
  endif()
  find_package(Python3 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.10 CONFIG REQUIRED)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_compile_options(-Wall -Wextra)
if(LAMINA_SANITIZE)
  # -O1: what AddressSanitizer recommends, and Eigen at -O0 runs 20-50x slower, which keeps
  # the solver tests out of CI's time. Debug still keeps assertions (no NDEBUG) and -g.
  # -fno-sanitize-recover: undefined behaviour aborts the test instead of printing and passing.
  add_compile_options(-O1 -fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined -fno-sanitize-recover=all)
endif()

# The git hash goes into every manifest.json; computed at configure time.
execute_process(COMMAND git rev-parse --short=12 HEAD
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE LAMINA_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT LAMINA_GIT_HASH)
  set(LAMINA_GIT_HASH "unknown")
endif()

# One static library per folder of src/lamina, so a folder builds and tests on its own.
# geometry/triangulation.cpp, the only file that includes CGAL, is a module of its own, with
# its change log (geometry/topology_op.cpp).
function(lamina_module name dir)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/lamina/${dir}/*.cpp)
  list(FILTER srcs EXCLUDE REGEX "geometry/(triangulation|topology_op)\\.cpp$")
  if(name STREQUAL "triangulation")
    set(srcs ${CMAKE_SOURCE_DIR}/src/lamina/geometry/triangulation.cpp
             ${CMAKE_SOURCE_DIR}/src/lamina/geometry/topology_op.cpp)
  endif()
  set(kind PUBLIC)
  if(EXISTS "${srcs}" OR srcs MATCHES ";")
    add_library(lamina_${name} STATIC ${srcs})
  else()
    # A folder with no sources yet is a header-only module.
    add_library(lamina_${name} INTERFACE)
    set(kind INTERFACE)
  endif()
  target_include_directories(lamina_${name} ${kind} ${CMAKE_SOURCE_DIR}/src)
  target_link_libraries(lamina_${name} ${kind} Eigen3::Eigen ${ARGN})
endfunction()

lamina_module(core core nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(lamina_core PRIVATE LAMINA_VERSION="${PROJECT_VERSION}"
                                               LAMINA_GIT_HASH="${LAMINA_GIT_HASH}")
lamina_module(geometry geometry lamina_core)
lamina_module(mesh mesh lamina_geometry)
lamina_module(triangulation geometry lamina_mesh)
if(EXISTS ${CMAKE_SOURCE_DIR}/src/lamina/geometry/triangulation.cpp)
  target_link_libraries(lamina_triangulation PRIVATE CGAL::CGAL)
endif()
lamina_module(scene scene lamina_geometry nlohmann_json::nlohmann_json)
lamina_module(physics physics lamina_mesh lamina_scene TBB::tbb)
lamina_module(io io lamina_mesh lamina_scene PNG::PNG)
lamina_module(fracture fracture lamina_physics lamina_triangulation)
lamina_module(remesh remesh lamina_fracture)
lamina_module(sim sim lamina_physics lamina_fracture lamina_remesh lamina_triangulation lamina_scene lamina_io
              spdlog::spdlog fmt::fmt)
lamina_module(render render lamina_io lamina_fracture PNG::PNG TBB::tbb)
lamina_module(sweep sweep lamina_sim lamina_render)

add_library(lamina INTERFACE)
target_link_libraries(lamina INTERFACE lamina_sim lamina_render lamina_sweep)

add_executable(lamina_cli app/lamina.cpp)
set_target_properties(lamina_cli PROPERTIES OUTPUT_NAME lamina)
target_link_libraries(lamina_cli PRIVATE lamina CLI11::CLI11 spdlog::spdlog)

install(TARGETS lamina_cli RUNTIME DESTINATION bin)
if(LAMINA_PYTHON)
  add_subdirectory(python)
endif()

if(LAMINA_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LAMINA_BENCH)
  add_subdirectory(bench)
endif()
