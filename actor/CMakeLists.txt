# actor: the solver-actor process (a library with the loop, a thin main).
add_library(ssc_actor
  actor.cc
  density_cap.cc
  evaluate.cc
  goal_source.cc
  policy.cc
  unroll.cc
)
add_library(ssc::actor ALIAS ssc_actor)
target_include_directories(ssc_actor PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_actor
  PUBLIC ssc::base ssc::trajectory ssc::env ssc::dds
  PRIVATE ssc::models ssc::nn ssc::rl ssc::process ssc_warnings ssc_arch)

add_executable(actor main.cc)
target_link_libraries(actor PRIVATE ssc::actor ssc::process ssc_warnings ssc_arch)

add_executable(solver_eval solver_eval_main.cc)
target_link_libraries(solver_eval PRIVATE ssc::actor ssc::base ssc::env ssc::nn ssc_warnings ssc_arch)
