# The process runtime every role is built on: start-up, DDS node + status, cadences,
# checkpoints, parameter publish/subscribe, the episode-result stream, teardown, the learner loop.
add_library(ssc_process learner_loop.cc process.cc)
add_library(ssc::process ALIAS ssc_process)
target_link_libraries(ssc_process
  PUBLIC ssc::base ssc::dds ssc::nn
  PRIVATE ssc_warnings ssc_arch)
