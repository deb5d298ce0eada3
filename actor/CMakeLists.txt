# actor: the solver-actor process (a library with the loop, a thin main).

# The goal sources (actor/goal_source.h): the registry and one file per source, each holding a
# registrar that nothing references by symbol. A linker takes an object out of a static archive
# only to resolve a symbol, so this archive is linked whole ($<LINK_LIBRARY:WHOLE_ARCHIVE,...>,
# as env/CMakeLists.txt explains) through ssc::actor, the only target that may name it.
add_library(ssc_actor_goal_sources STATIC
  goal_source.cc
  desired_goal_source.cc
  goal_gan_goal_source.cc
  oracle_goal_source.cc
  setter_goal_source.cc
  uniform_goal_source.cc
)
target_include_directories(ssc_actor_goal_sources PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_actor_goal_sources
  PUBLIC ssc::base ssc::env ssc::dds
  PRIVATE ssc::models ssc::nn ssc::process ssc_warnings ssc_arch)

add_library(ssc_actor
  actor.cc
  evaluate.cc
  policy.cc
  unroll.cc
)
add_library(ssc::actor ALIAS ssc_actor)
target_include_directories(ssc_actor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_actor
  PUBLIC ssc::base ssc::trajectory ssc::env ssc::dds "$<LINK_LIBRARY:WHOLE_ARCHIVE,ssc_actor_goal_sources>"
  PRIVATE ssc::models ssc::nn ssc::process ssc_warnings ssc_arch)

ssc_config_table(ssc_actor_keys SOURCES actor_keys.cc goal_gan_keys.cc)

add_executable(actor main.cc)
target_link_libraries(actor PRIVATE ssc::actor ssc::process ssc_warnings ssc_arch)
