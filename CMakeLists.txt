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
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
add_compile_options(-Wall -Wextra)
if(DEMCAL_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt REQUIRED)
find_package(Ceres REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(Catch2 2 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenMP REQUIRED)

# Build identity recorded in every result file.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE DEMCAL_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT DEMCAL_GIT)
  set(DEMCAL_GIT "unknown")
endif()
configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/demcal/version.hpp @ONLY)

# One library per layer; the dependency direction is dem <- experiments <- objectives <- optimizers.
function(demcal_library name dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${dir}/*.cpp)
  add_library(${name} STATIC ${srcs})
  target_include_directories(${name} PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
endfunction()

demcal_library(demcal_dem dem)
target_link_libraries(demcal_dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)

demcal_library(demcal_experiments experiments)
target_link_libraries(demcal_experiments PUBLIC demcal_dem tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

demcal_library(demcal_objectives objectives)
target_link_libraries(demcal_objectives PUBLIC demcal_experiments)

demcal_library(demcal_optimizers optimizers)
target_link_libraries(demcal_optimizers PUBLIC demcal_objectives NLopt::nlopt_cxx Ceres::ceres Boost::headers)

demcal_library(demcal_diagnosis diagnosis)
target_link_libraries(demcal_diagnosis PUBLIC demcal_optimizers)

file(GLOB app_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.cpp ${CMAKE_SOURCE_DIR}/bench/*.cpp)
add_executable(demcal ${app_srcs})
target_link_libraries(demcal PRIVATE demcal_diagnosis Boost::program_options)
set_target_properties(demcal PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
include(Catch)
# One test executable per layer so that each can be built and run on its own.
foreach(layer dem experiments objectives optimizers diagnosis apps)
  file(GLOB test_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${layer}/*.cpp)
  if(test_srcs)
    add_executable(test_${layer} ${CMAKE_SOURCE_DIR}/tests/catch_main.cpp ${test_srcs})
    target_link_libraries(test_${layer} PRIVATE demcal_diagnosis Catch2::Catch2)
    target_compile_definitions(test_${layer} PRIVATE DEMCAL_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      DEMCAL_BINARY_DIR="${CMAKE_BINARY_DIR}")
    catch_discover_tests(test_${layer} TEST_PREFIX "${layer}:" PROPERTIES TIMEOUT 1200)
  endif()
endforeach()
