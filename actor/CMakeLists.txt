# actor: the solver-actor process (a library with the loop, a thin main).
if(NOT TARGET ssc::models OR NOT TARGET ssc::dds)
  # Until common/models lands (built in parallel), the actor cannot be built.
  message(STATUS "actor: ssc::models or ssc::dds missing, not built")
  return()
endif()
add_library(ssc_actor
  actor.cc
  evaluate.cc
  goal_source.cc
  policy.cc
  unroll.cc
)
add_library(ssc::actor ALIAS ssc_actor)
target_include_directories(ssc_actor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_actor
  PUBLIC ssc::base ssc::env
  PRIVATE ssc::models ssc::nn ssc::dds ssc::rl ssc_warnings ssc_arch)

add_executable(actor main.cc)
target_link_libraries(actor PRIVATE ssc::actor ssc::base ssc_warnings ssc_arch)

add_executable(solver_eval solver_eval_main.cc)
target_link_libraries(solver_eval PRIVATE ssc::actor ssc::base ssc::env ssc::nn ssc_warnings ssc_arch)
