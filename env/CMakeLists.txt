# env: every environment behind one interface and one registry (env/README.md).
#
#   ssc::env_spec  every env's registration (spec, params, and weak references to its factory
#                  and expert: env/env.h, "One registration per env"), EnvParams, SpecOf.
#                  Links only ssc::base: learners link this, and their factories stay null.
#   ssc::env       the Env base, MakeEnv, experts and every env's implementation (one static
#                  library per env folder, ssc_env_<name>, which may carry heavy dependencies
#                  and defines the factory and expert the registration names).
#                  Links OpenCV; only processes that step envs (actor, viewer, tests) link it.
# Never DDS or nn.
#
# Registration is static: each env's spec source holds a registrar object that nothing
# references by symbol, and a linker pulls an object file out of a static archive only to
# resolve a symbol, so it would drop it; nor does a weak reference (the registration's factory)
# pull in the object defining it. Rather than OBJECT libraries (their objects reach only the
# targets that link them directly, not an executable linking them through another static
# library such as ssc_actor), the archives are linked through
# $<LINK_LIBRARY:WHOLE_ARCHIVE,...> (CMake >= 3.24): the feature travels with the usage
# requirements to the final link line, where --whole-archive keeps every object (so every
# registrar, and where ssc::env is linked every factory the weak references then bind to);
# CMake emits a library once even when reached through several paths. Link the archives only
# through ssc::env_spec / ssc::env: naming one plainly as well is a CMake error (mixed features).

# --- spec side ---------------------------------------------------------------------------
add_library(ssc_env_spec_lib STATIC env_spec.cc)  # each env adds its *_spec.cc (ssc_add_env)
target_include_directories(ssc_env_spec_lib PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_env_spec_lib PUBLIC ssc::base PRIVATE ssc_warnings ssc_arch)
add_library(ssc_env_spec INTERFACE)
target_link_libraries(ssc_env_spec INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,ssc_env_spec_lib>")
add_library(ssc::env_spec ALIAS ssc_env_spec)

# --- instance side -----------------------------------------------------------------------
add_library(ssc_env_core STATIC env.cc experts.cc)
target_include_directories(ssc_env_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_env_core
  PUBLIC ssc::base ssc::env_spec
  PRIVATE opencv_core opencv_imgproc ssc_warnings ssc_arch)
add_library(ssc_env INTERFACE)  # ssc_add_env links every env's library into it
target_link_libraries(ssc_env INTERFACE ssc_env_core)
add_library(ssc::env ALIAS ssc_env)

# ssc_add_env(<name> SPEC_SOURCES <files> SOURCES <files> [LIBS <libs>])
# Called from env/<name>/CMakeLists.txt. SPEC_SOURCES (the env's registration; ssc::base only)
# join ssc_env_spec_lib; SOURCES (the Env subclass, the factory and expert its registration
# names) become the static library ssc_env_<name>, linking LIBS privately, whole-archived into
# ssc::env.
function(ssc_add_env name)
  cmake_parse_arguments(ARG "" "" "SPEC_SOURCES;SOURCES;LIBS" ${ARGN})
  if(NOT ARG_SPEC_SOURCES OR NOT ARG_SOURCES)
    message(FATAL_ERROR "ssc_add_env(${name}): SPEC_SOURCES and SOURCES are both required")
  endif()
  list(TRANSFORM ARG_SPEC_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
  target_sources(ssc_env_spec_lib PRIVATE ${ARG_SPEC_SOURCES})
  add_library(ssc_env_${name} STATIC ${ARG_SOURCES})
  target_link_libraries(ssc_env_${name} PUBLIC ssc_env_core PRIVATE ${ARG_LIBS} ssc_warnings ssc_arch)
  target_link_libraries(ssc_env INTERFACE "$<LINK_LIBRARY:WHOLE_ARCHIVE,ssc_env_${name}>")
endfunction()

# Every folder with a CMakeLists.txt except tools/ is an env: adding one is adding a folder.
file(GLOB env_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(list_file ${env_lists})
  get_filename_component(dir ${list_file} DIRECTORY)
  get_filename_component(dir_name ${dir} NAME)
  if(NOT dir_name STREQUAL "tools")
    add_subdirectory(${dir_name})
  endif()
endforeach()

ssc_config_table(ssc_env_keys SOURCES env_keys.cc)

add_subdirectory(tools)
