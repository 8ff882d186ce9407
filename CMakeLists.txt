cmake_minimum_required(VERSION 3.20)
project(hrad LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HRAD_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(HRAD_BENCHMARKS "Build the Google Benchmark programs" ON)

# Every dependency in CONFIG mode; CGAL last, since its config adds Find modules that
# break later lookups.
find_package(Eigen3 3.4 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(GTest CONFIG REQUIRED)
if(HRAD_BENCHMARKS)
  find_package(benchmark CONFIG REQUIRED)
endif()
find_package(CGAL CONFIG REQUIRED)

set(HRAD_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wno-unused-parameter)
if(HRAD_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# One static library from the folders of DESIGN.md, in the order data flows.
set(HRAD_STAGES scene kernels hierarchy solvers render experiments)
set(HRAD_SOURCES)
foreach(stage ${HRAD_STAGES})
  file(GLOB stage_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${stage}/*.cpp)
  list(APPEND HRAD_SOURCES ${stage_sources})
endforeach()
add_library(hrad_lib STATIC ${HRAD_SOURCES})
target_include_directories(hrad_lib PUBLIC ${CMAKE_SOURCE_DIR} /usr/include/stb)
target_compile_options(hrad_lib PRIVATE ${HRAD_WARNINGS})
target_link_libraries(hrad_lib
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json TBB::tbb
  PRIVATE embree OpenEXR::OpenEXR tinyobjloader::tinyobjloader_double CGAL::CGAL)
target_compile_definitions(hrad_lib PUBLIC HRAD_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.cpp)
add_executable(hrad ${app_sources})
target_compile_options(hrad PRIVATE ${HRAD_WARNINGS})
target_link_libraries(hrad PRIVATE hrad_lib CLI11::CLI11)

# Tests: one GoogleTest program per stage folder, run by ctest.
enable_testing()
include(GoogleTest)
foreach(stage scene kernels hierarchy solvers render experiments apps)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${stage}/*.cpp)
  if(test_sources)
    add_executable(test_${stage} ${test_sources})
    target_compile_options(test_${stage} PRIVATE ${HRAD_WARNINGS})
    target_link_libraries(test_${stage} PRIVATE hrad_lib embree OpenEXR::OpenEXR GTest::gtest_main)
    target_compile_definitions(test_${stage} PRIVATE HRAD_BINARY="$<TARGET_FILE:hrad>"
                                                     HRAD_TEST_DATA="${CMAKE_SOURCE_DIR}/tests/data")
    if(stage STREQUAL "apps")
      add_dependencies(test_${stage} hrad)  # these tests run the command itself
    endif()
    gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# Benchmarks: one Google Benchmark program per file in benchmarks/.
if(HRAD_BENCHMARKS)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/benchmarks/*.cpp)
  foreach(src ${bench_sources})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_compile_options(${name} PRIVATE ${HRAD_WARNINGS})
    target_link_libraries(${name} PRIVATE hrad_lib embree benchmark::benchmark)
  endforeach()
endif()
