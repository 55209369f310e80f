cmake_minimum_required(VERSION 3.22)
project(demcal VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
option(DEMCAL_NATIVE "Tune for the build machine's CPU (-march=native)" OFF)
option(DEMCAL_PHASE_TIMING "Time the parts of each thread's force pass (bench/phase_breakdown.sh)" OFF)
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra)
# No fused multiply-add contraction: the contact kernels are compiled for several vector widths (see
# dem/sphere_contact.hpp), and a contact must give the same bits whichever one runs it.
add_compile_options(-ffp-contract=off)
if(DEMCAL_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt_cxx NAMES NLopt PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx NO_DEFAULT_PATH QUIET)
if(NOT TARGET NLopt::nlopt_cxx)
  find_package(NLopt REQUIRED)
endif()
find_package(Ceres REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Catch2 2 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED)

# Build identity recorded in every result file: written at configure time and refreshed at every build.
set(DEMCAL_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/demcal/version.hpp)
set(DEMCAL_VERSION_ARGS -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${DEMCAL_VERSION_HEADER}
  -DPROJECT_VERSION=${PROJECT_VERSION} -DCMAKE_BUILD_TYPE=${CMAKE_BUILD_TYPE})
execute_process(COMMAND ${CMAKE_COMMAND} ${DEMCAL_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/cmake/git_version.cmake)
add_custom_target(demcal_version
  COMMAND ${CMAKE_COMMAND} ${DEMCAL_VERSION_ARGS} -P ${CMAKE_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${DEMCAL_VERSION_HEADER} VERBATIM)

# One library per layer; the dependency direction is dem <- experiments <- objectives <- optimizers.
# A layer without sources yet is an interface library, so the chain links either way.
function(demcal_library name dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
    target_link_libraries(${name} PUBLIC ${ARGN})
    add_dependencies(${name} demcal_version)
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

demcal_library(demcal_dem dem Eigen3::Eigen OpenMP::OpenMP_CXX)
# The contact loops are large always-inline compositions; past GCC's growth limits it keeps Eigen's
# 3-vector operators out of line and passes every contact through memory. Forcing Eigen's own inline
# hint inside the engine keeps them in registers. sqrt never needs errno here.
target_compile_definitions(demcal_dem PRIVATE "EIGEN_STRONG_INLINE=inline __attribute__((always_inline))")
target_compile_options(demcal_dem PRIVATE -fno-math-errno)
if(DEMCAL_PHASE_TIMING)
  target_compile_definitions(demcal_dem PRIVATE DEMCAL_PHASE_TIMING)
endif()
# The sphere lanes (contacts, steps) select between results instead of branching; without trapping math the
# compiler may compute both sides of a select (a square root or quotient it then discards) and so
# vectorise the loop. It changes no result: nothing here enables floating-point traps.
set_source_files_properties(${CMAKE_SOURCE_DIR}/dem/sphere_contact.cpp ${CMAKE_SOURCE_DIR}/dem/sphere_advance.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
demcal_library(demcal_experiments experiments demcal_dem tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
demcal_library(demcal_objectives objectives demcal_experiments)
demcal_library(demcal_optimizers optimizers demcal_objectives NLopt::nlopt_cxx Ceres::ceres Boost::headers)
demcal_library(demcal_diagnosis diagnosis demcal_optimizers)

file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.cpp ${CMAKE_SOURCE_DIR}/bench/*.cpp)
add_executable(demcal ${app_srcs})
target_link_libraries(demcal PRIVATE demcal_diagnosis Boost::program_options)
set_target_properties(demcal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
add_dependencies(demcal demcal_version)

enable_testing()
include(Catch)
# One test executable per layer so that each can be built and run on its own.
foreach(layer dem experiments objectives optimizers diagnosis apps)
  file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${layer}/*.cpp)
  if(test_srcs)
    add_executable(test_${layer} ${CMAKE_SOURCE_DIR}/tests/catch_main.cpp ${test_srcs})
    target_link_libraries(test_${layer} PRIVATE demcal_diagnosis Catch2::Catch2)
    add_dependencies(test_${layer} demcal_version)
    target_compile_definitions(test_${layer} PRIVATE DEMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      DEMCAL_BINARY_DIR="${CMAKE_BINARY_DIR}")
    catch_discover_tests(test_${layer} TEST_PREFIX "${layer}:" PROPERTIES TIMEOUT 1200)
  endif()
endforeach()
# The apps tests run the demcal executable itself.
if(TARGET test_apps)
  add_dependencies(test_apps demcal)
endif()
