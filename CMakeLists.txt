cmake_minimum_required(VERSION 3.16)
project(flatquad VERSION 0.1.0 DESCRIPTION "Flatness-based quadrotor trajectory planning and robust tracking" LANGUAGES CXX)

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(FLATQUAD_TOP_LEVEL ON)
else()
  set(FLATQUAD_TOP_LEVEL OFF)
endif()

# pip (scikit-build-core, pyproject.toml) builds only the Python package: no tests or examples
# unless the build directory already has them (scripts/test.sh reuses build/release).
if(FLATQUAD_TOP_LEVEL AND NOT DEFINED SKBUILD)
  set(FLATQUAD_DEVELOPER_BUILD ON)
else()
  set(FLATQUAD_DEVELOPER_BUILD OFF)
endif()
option(FLATQUAD_BUILD_CLI "Build flatquad-plan and flatquad-track" ${FLATQUAD_TOP_LEVEL})
option(FLATQUAD_BUILD_TESTS "Build the test suite" ${FLATQUAD_DEVELOPER_BUILD})
option(FLATQUAD_BUILD_EXAMPLES "Build the examples" ${FLATQUAD_DEVELOPER_BUILD})
option(FLATQUAD_BUILD_PYTHON "Build the Python package (pybind11; docs/python.md)" ${FLATQUAD_TOP_LEVEL})
option(FLATQUAD_BUILD_BENCH "Build the benchmarks (Google Benchmark)" OFF)
option(FLATQUAD_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(FLATQUAD_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLATQUAD_WERROR "Treat warnings as errors" OFF)
option(FLATQUAD_INSTALL "Generate the install target" ${FLATQUAD_DEVELOPER_BUILD})

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)

# ---- Dependencies ---------------------------------------------------------------------------
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
endif()
find_package(NLopt CONFIG QUIET)
find_package(SUNDIALS CONFIG QUIET)
find_package(muparser CONFIG QUIET)

# ---- Header-only library targets ------------------------------------------------------------
add_library(flatquad INTERFACE)
add_library(flatquad::flatquad ALIAS flatquad)
target_include_directories(flatquad INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(flatquad INTERFACE cxx_std_17)
target_link_libraries(flatquad INTERFACE Eigen3::Eigen)

set(FLATQUAD_COMPONENTS "")
if(TARGET PkgConfig::IPOPT)
  add_library(flatquad_ipopt INTERFACE)
  add_library(flatquad::ipopt ALIAS flatquad_ipopt)
  set_target_properties(flatquad_ipopt PROPERTIES EXPORT_NAME ipopt)
  target_link_libraries(flatquad_ipopt INTERFACE flatquad PkgConfig::IPOPT)
  list(APPEND FLATQUAD_COMPONENTS ipopt)
endif()
if(TARGET NLopt::nlopt)
  add_library(flatquad_nlopt INTERFACE)
  add_library(flatquad::nlopt ALIAS flatquad_nlopt)
  set_target_properties(flatquad_nlopt PROPERTIES EXPORT_NAME nlopt)
  target_link_libraries(flatquad_nlopt INTERFACE flatquad NLopt::nlopt)
  # solvers/solve.hpp compiles the NLopt branch only for targets that link NLopt (nlopt.h is on
  # the default include path, so __has_include cannot tell).
  target_compile_definitions(flatquad_nlopt INTERFACE FLATQUAD_HAVE_NLOPT=1)
  list(APPEND FLATQUAD_COMPONENTS nlopt)
endif()
if(TARGET SUNDIALS::cvode_shared)
  add_library(flatquad_cvode INTERFACE)
  add_library(flatquad::cvode ALIAS flatquad_cvode)
  set_target_properties(flatquad_cvode PROPERTIES EXPORT_NAME cvode)
  target_link_libraries(flatquad_cvode INTERFACE flatquad SUNDIALS::cvode_shared
    SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
  list(APPEND FLATQUAD_COMPONENTS cvode)
endif()
if(TARGET muparser::muparser)
  add_library(flatquad_muparser INTERFACE)
  add_library(flatquad::muparser ALIAS flatquad_muparser)
  set_target_properties(flatquad_muparser PROPERTIES EXPORT_NAME muparser)
  target_link_libraries(flatquad_muparser INTERFACE flatquad muparser::muparser)
  list(APPEND FLATQUAD_COMPONENTS muparser)
endif()
message(STATUS "flatquad: solver components found: ${FLATQUAD_COMPONENTS}")

# ---- Warnings and sanitizers for our own translation units -----------------------------------
add_library(flatquad_warnings INTERFACE)
target_compile_options(flatquad_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${FLATQUAD_WERROR}>:-Werror>)
if(FLATQUAD_SANITIZE)
  target_compile_options(flatquad_warnings INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(flatquad_warnings INTERFACE -fsanitize=address,undefined)
endif()

# ---- Subprojects ------------------------------------------------------------------------------
# The planner compiled once for our own executables, tests and benchmarks (src/compiled).
if(TARGET flatquad::ipopt AND TARGET flatquad::nlopt AND
   (FLATQUAD_BUILD_CLI OR FLATQUAD_BUILD_TESTS OR FLATQUAD_BUILD_BENCH))
  add_subdirectory(src/compiled)
endif()
if(FLATQUAD_BUILD_CLI)
  add_subdirectory(src/cli)
endif()
if(FLATQUAD_BUILD_PYTHON)
  if(NOT TARGET flatquad_cli_core)
    message(FATAL_ERROR "flatquad Python package: needs the command-line libraries "
      "(FLATQUAD_BUILD_CLI=ON), or configure with -DFLATQUAD_BUILD_PYTHON=OFF")
  endif()
  add_subdirectory(python)
endif()
if(FLATQUAD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(FLATQUAD_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(FLATQUAD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(FLATQUAD_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- Install and package config --------------------------------------------------------------
if(FLATQUAD_INSTALL)
  include(CMakePackageConfigHelpers)
  set(FLATQUAD_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/flatquad)
  install(DIRECTORY include/flatquad DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS flatquad EXPORT flatquadTargets)
  install(EXPORT flatquadTargets NAMESPACE flatquad:: DESTINATION ${FLATQUAD_CMAKE_DIR})
  foreach(component IN LISTS FLATQUAD_COMPONENTS)
    install(TARGETS flatquad_${component} EXPORT flatquad_${component}Targets)
    install(EXPORT flatquad_${component}Targets NAMESPACE flatquad:: DESTINATION ${FLATQUAD_CMAKE_DIR})
  endforeach()
  configure_package_config_file(cmake/flatquadConfig.cmake.in
    ${PROJECT_BINARY_DIR}/flatquadConfig.cmake INSTALL_DESTINATION ${FLATQUAD_CMAKE_DIR})
  # Header-only: the version file must not depend on the pointer size of the building machine.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/flatquadConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/flatquadConfig.cmake
    ${PROJECT_BINARY_DIR}/flatquadConfigVersion.cmake DESTINATION ${FLATQUAD_CMAKE_DIR})
endif()
