cmake_minimum_required(VERSION 3.18)
project(freeswing VERSION 0.1.0 LANGUAGES CXX)

# One build serves three consumers: the Python extension (scikit-build-core), the compiled apps,
# and the GoogleTest suite. Sources are globbed so that a new concept is one new file.
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(FREESWING_BUILD_TESTS "Build the GoogleTest suite" OFF)
option(FREESWING_BUILD_PYTHON "Build the pybind11 module freeswing._core" ON)
option(FREESWING_BUILD_APPS "Build the compiled command-line apps" ON)
option(FREESWING_DEV_INPLACE "Copy _core into python/freeswing after each build (development)" OFF)
option(FREESWING_STUBS "Generate the type stubs of _core with pybind11-stubgen" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(orocos_kdl REQUIRED)
find_package(urdfdom REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(OpenMP REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # sha256 of a run's files (output_run.cpp)
find_package(ompl QUIET)
find_package(fcl REQUIRED)      # collision checking (cpp/src/collision)
find_package(assimp REQUIRED)   # mesh files of URDF links and obstacles

if(TARGET yaml-cpp::yaml-cpp)
  set(FREESWING_YAML yaml-cpp::yaml-cpp)
else()
  set(FREESWING_YAML yaml-cpp)
endif()

# Sources by paper stage: cpp/src/<stage>/*.cpp; private headers beside their sources (cpp/src/<stage>/*.hpp).
file(GLOB_RECURSE FREESWING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/*.cpp)
# CasADi (its C++ library, headers, CMake config and bundled IPOPT come with the pip wheel
# `casadi`, tools/setup.sh): the ocp controller (cpp/src/dynamics/controller_ocp*.cpp). Found
# through the Python that has it; without it the ocp sources are left out and ocp is unregistered.
option(FREESWING_WITH_CASADI "Build the ocp controller on CasADi/IPOPT (pip casadi)" ON)
if(FREESWING_WITH_CASADI AND NOT casadi_DIR)
  if(Python_EXECUTABLE)  # scikit-build-core's interpreter (pip install)
    set(FREESWING_PY3 ${Python_EXECUTABLE})
  else()
    find_program(FREESWING_PY3 NAMES python3 python)
  endif()
  if(FREESWING_PY3)
    execute_process(COMMAND ${FREESWING_PY3} -c "import casadi, os; print(os.path.join(os.path.dirname(casadi.__file__), 'cmake'))"
      OUTPUT_VARIABLE FREESWING_CASADI_CMAKE OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE _casadi_rc)
    if(_casadi_rc EQUAL 0 AND EXISTS "${FREESWING_CASADI_CMAKE}/casadi-config.cmake")
      set(casadi_DIR ${FREESWING_CASADI_CMAKE})
    endif()
  endif()
endif()
if(FREESWING_WITH_CASADI)
  find_package(casadi CONFIG QUIET)
endif()
if(NOT casadi_FOUND)
  list(FILTER FREESWING_SOURCES EXCLUDE REGEX "controller_ocp[^/]*\\.cpp$")
  message(STATUS "freeswing: casadi not found (pip install casadi): the ocp controller is not built")
endif()
add_library(freeswing_core STATIC ${FREESWING_SOURCES})
target_include_directories(freeswing_core PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include ${orocos_kdl_INCLUDE_DIRS} ${urdfdom_INCLUDE_DIRS})
target_include_directories(freeswing_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src)
find_library(OROCOS_KDL_LIB NAMES orocos-kdl HINTS ${orocos_kdl_LIBRARY_DIRS})
target_link_libraries(freeswing_core PUBLIC Eigen3::Eigen ${OROCOS_KDL_LIB} ${urdfdom_LIBRARIES}
  ${FREESWING_YAML} OpenMP::OpenMP_CXX OpenSSL::Crypto)
target_link_libraries(freeswing_core PRIVATE fcl)
if(TARGET assimp::assimp)
  target_link_libraries(freeswing_core PRIVATE assimp::assimp)
else()
  target_link_libraries(freeswing_core PRIVATE ${ASSIMP_LIBRARIES})
endif()
if(casadi_FOUND)
  # The wheel's libraries sit in its package folder: the rpath lets apps, tests and _core find
  # libcasadi and its plugins (IPOPT is loaded by CasADi at run time from the same folder).
  get_target_property(_casadi_lib casadi::casadi IMPORTED_LOCATION_RELEASE)
  get_filename_component(FREESWING_CASADI_LIBDIR "${_casadi_lib}" DIRECTORY)
  target_link_libraries(freeswing_core PUBLIC casadi::casadi)
  target_compile_definitions(freeswing_core PUBLIC FREESWING_HAVE_CASADI=1)
  set(CMAKE_BUILD_RPATH ${CMAKE_BUILD_RPATH} ${FREESWING_CASADI_LIBDIR})
  set(CMAKE_INSTALL_RPATH ${CMAKE_INSTALL_RPATH} ${FREESWING_CASADI_LIBDIR})
  message(STATUS "freeswing: casadi ${casadi_VERSION} from ${FREESWING_CASADI_LIBDIR}")
endif()
if(ompl_FOUND OR OMPL_FOUND)
  target_include_directories(freeswing_core PUBLIC ${OMPL_INCLUDE_DIRS})
  target_link_libraries(freeswing_core PUBLIC ${OMPL_LIBRARIES})
  target_compile_definitions(freeswing_core PUBLIC FREESWING_HAVE_OMPL=1)
endif()
target_compile_options(freeswing_core PRIVATE -Wall -Wextra -Wno-unused-parameter)
target_compile_definitions(freeswing_core PUBLIC
  FREESWING_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
# The version goes into each run's manifest (one file, so a version bump rebuilds only it).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/core/output_run.cpp PROPERTIES
  COMPILE_DEFINITIONS FREESWING_VERSION="${PROJECT_VERSION}")

if(FREESWING_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  if(NOT pybind11_DIR)
    execute_process(COMMAND ${Python_EXECUTABLE} -m pybind11 --cmakedir
      OUTPUT_VARIABLE pybind11_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
  endif()
  find_package(pybind11 CONFIG REQUIRED)
  file(GLOB FREESWING_BINDINGS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/bindings/*.cpp)
  pybind11_add_module(_core ${FREESWING_BINDINGS})
  target_link_libraries(_core PRIVATE freeswing_core)
  install(TARGETS _core LIBRARY DESTINATION freeswing)
  if(FREESWING_DEV_INPLACE)
    add_custom_command(TARGET _core POST_BUILD COMMAND ${CMAKE_COMMAND} -E copy
      $<TARGET_FILE:_core> ${CMAKE_CURRENT_SOURCE_DIR}/python/freeswing/)
  endif()
  # Type stubs of _core (pybind11-stubgen), shipped beside it with py.typed: the module is
  # imported alone (an empty freeswing package around it), and any C++ type left in a
  # signature fails the build.
  if(FREESWING_STUBS)
    execute_process(COMMAND ${Python_EXECUTABLE} -c "import pybind11_stubgen" RESULT_VARIABLE _no_stubgen
                    OUTPUT_QUIET ERROR_QUIET)
    if(_no_stubgen)
      message(FATAL_ERROR "pybind11-stubgen is needed for the type stubs: pip install pybind11-stubgen "
                          "(or configure with -DFREESWING_STUBS=OFF)")
    endif()
    set(_stubs ${CMAKE_CURRENT_BINARY_DIR}/stubgen)
    add_custom_command(TARGET _core POST_BUILD
      COMMAND ${CMAKE_COMMAND} -E make_directory ${_stubs}/pkg/freeswing
      COMMAND ${CMAKE_COMMAND} -E touch ${_stubs}/pkg/freeswing/__init__.py
      COMMAND ${CMAKE_COMMAND} -E copy $<TARGET_FILE:_core> ${_stubs}/pkg/freeswing/
      COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${_stubs}/pkg ${Python_EXECUTABLE} -m pybind11_stubgen
              freeswing._core -o ${_stubs}/out --exit-code
      VERBATIM)
    install(FILES ${_stubs}/out/freeswing/_core.pyi DESTINATION freeswing)
    if(FREESWING_DEV_INPLACE)
      add_custom_command(TARGET _core POST_BUILD COMMAND ${CMAKE_COMMAND} -E copy
        ${_stubs}/out/freeswing/_core.pyi ${CMAKE_CURRENT_SOURCE_DIR}/python/freeswing/)
    endif()
  endif()
endif()

if(FREESWING_BUILD_APPS)
  file(GLOB FREESWING_APPS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/apps/*.cpp)
  foreach(app_src ${FREESWING_APPS})
    get_filename_component(app ${app_src} NAME_WE)
    string(REPLACE "_" "-" app_name ${app})
    add_executable(${app_name} ${app_src})
    target_link_libraries(${app_name} PRIVATE freeswing_core)
    if(SKBUILD)
      # Installed into the environment's bin/ beside the `freeswing` console script.
      install(TARGETS ${app_name} RUNTIME DESTINATION ${SKBUILD_SCRIPTS_DIR})
    else()
      install(TARGETS ${app_name} RUNTIME DESTINATION bin)
    endif()
  endforeach()
endif()

if(FREESWING_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE FREESWING_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/*.cpp)
  add_executable(freeswing_tests ${FREESWING_TESTS})
  target_link_libraries(freeswing_tests PRIVATE freeswing_core GTest::gtest GTest::gtest_main)
  # Tests may check private kernels too.
  target_include_directories(freeswing_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src
    ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp)
  include(GoogleTest)
  gtest_discover_tests(freeswing_tests WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    DISCOVERY_TIMEOUT 60)
  file(GLOB FREESWING_BENCH CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
  foreach(b_src ${FREESWING_BENCH})
    get_filename_component(b ${b_src} NAME_WE)
    add_executable(${b} ${b_src})
    target_link_libraries(${b} PRIVATE freeswing_core)
  endforeach()
  target_link_libraries(bench_collision_broadphase PRIVATE fcl)  # FCL's managers, compared directly
  # examples/cpp: programs that use the public headers only (cpp/include), each run by ctest.
  # One target builds them all (tools/sanitize.sh builds it beside the test binary).
  file(GLOB FREESWING_EXAMPLES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/examples/cpp/*.cpp)
  add_custom_target(freeswing_examples)
  foreach(e_src ${FREESWING_EXAMPLES})
    get_filename_component(e ${e_src} NAME_WE)
    add_executable(example_${e} ${e_src})
    add_dependencies(freeswing_examples example_${e})
    target_link_libraries(example_${e} PRIVATE freeswing_core)
    add_test(NAME example_${e} COMMAND example_${e} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  endforeach()
endif()

if(SKBUILD)
  # Robots and scenarios ship in the wheel as freeswing/data (see python/freeswing/data.py).
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/data/ DESTINATION freeswing/data)
endif()
