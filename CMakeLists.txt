cmake_minimum_required(VERSION 3.25)
# idlc generates C: the C language must be enabled or the topic descriptors silently vanish.
project(setter_solver_curricula VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(SSC_NATIVE "Compile everything for the build machine's CPU (-march=native): the binaries may then die with SIGILL on another host; the hot kernels choose their instruction set at run time either way (common/nn/kernels.h)" OFF)
option(SSC_BUILD_TESTS "Build unit/integration tests and benchmarks" ON)
# The libFuzzer target tests/bench/fuzz (the `fuzz` preset): clang only; every target is then
# built with coverage instrumentation, ASan and UBSan. Never part of the ci build.
option(SSC_FUZZ "Build the libFuzzer target cdr_fuzz (clang)" OFF)

find_program(SSC_CCACHE ccache)
if(SSC_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${SSC_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${SSC_CCACHE})
endif()

if(SSC_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SSC_FUZZ needs clang (cmake --preset fuzz); the compiler is ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CycloneDDS REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# nlohmann-json3-dev (/usr/share/cmake/nlohmann_json): JSON lines written and read.
find_package(nlohmann_json 3.10 REQUIRED)
# libcli11-dev (/usr/share/cmake/CLI11): command-line flags of every process.
find_package(CLI11 2.1 REQUIRED)
# libgif-dev (CMake's FindGIF module): the env viewer's animated GIFs.
find_package(GIF 5 REQUIRED)

# Warnings are PRIVATE to each target: ssc_warnings(target).
add_library(ssc_warnings INTERFACE)
target_compile_options(ssc_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)
add_library(ssc_arch INTERFACE)
if(SSC_NATIVE)
  target_compile_options(ssc_arch INTERFACE -march=native)
endif()

# Config tables (common/base/config_table.h): one YAML file drives every process, so every
# executable must know every component's keys. A table registers itself at static
# initialisation from an object nothing references by symbol, which a static archive would drop:
# ssc_config_table(<name> SOURCES <files> [LIBS <libs>] [LINK <libs>]) compiles a folder's
# tables into an OBJECT library (LIBS give the headers of the structs they fill), and
# ssc::config_tables, made at the end of this file, hands every table's objects to every
# executable as sources. Most objects use only ssc::base symbols, so an executable gains no
# other library by them; LINK names the libraries a table's objects do use, which every
# executable then links too (the setter's loss terms, whose keys are declared in each term's
# file: setter_learner/CMakeLists.txt).
function(ssc_config_table name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LINK" ${ARGN})
  add_library(${name} OBJECT ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ssc::base ${ARG_LIBS} ${ARG_LINK} ssc_warnings ssc_arch)
  set_property(GLOBAL APPEND PROPERTY SSC_CONFIG_TABLES ${name})
  set_property(GLOBAL APPEND PROPERTY SSC_CONFIG_TABLE_LINKS ${ARG_LINK})
endfunction()

add_subdirectory(common/base)
add_subdirectory(common/trajectory)
add_subdirectory(idl)
add_subdirectory(common/dds)
add_subdirectory(common/nn)
add_subdirectory(common/models)
add_subdirectory(common/rl)
add_subdirectory(common/process)
add_subdirectory(env)
add_subdirectory(actor)
add_subdirectory(solver_learner)
add_subdirectory(setter_learner)
add_subdirectory(deploy/tools)

if(SSC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# Every config table, linked into every executable of the build (tests and tools included):
# a process that parses the shared YAML file must accept every key in it.
add_library(ssc_config_tables INTERFACE)
add_library(ssc::config_tables ALIAS ssc_config_tables)
get_property(ssc_tables GLOBAL PROPERTY SSC_CONFIG_TABLES)
foreach(table IN LISTS ssc_tables)
  target_sources(ssc_config_tables INTERFACE $<TARGET_OBJECTS:${table}>)
endforeach()
get_property(ssc_table_links GLOBAL PROPERTY SSC_CONFIG_TABLE_LINKS)
target_link_libraries(ssc_config_tables INTERFACE ssc::base ${ssc_table_links})

function(ssc_link_config_tables dir)
  get_property(targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    # SSC_NO_CONFIG_TABLES: an executable that reads no config (the fuzz target) skips them,
    # and with them every library their objects need.
    get_target_property(no_tables ${target} SSC_NO_CONFIG_TABLES)
    if(type STREQUAL "EXECUTABLE" AND NOT no_tables)
      target_link_libraries(${target} PRIVATE ssc::config_tables)
    endif()
  endforeach()
  get_property(subdirs DIRECTORY ${dir} PROPERTY SUBDIRECTORIES)
  foreach(subdir IN LISTS subdirs)
    ssc_link_config_tables(${subdir})
  endforeach()
endfunction()
ssc_link_config_tables(${PROJECT_SOURCE_DIR})
