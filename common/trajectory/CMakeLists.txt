# ssc::trajectory: the shape of one unroll and a view of its fields (header-only), the one
# vocabulary of the actor's unroll buffer, the Trajectory topic (common/dds) and the learner batch.
add_library(ssc_trajectory INTERFACE)
add_library(ssc::trajectory ALIAS ssc_trajectory)
target_link_libraries(ssc_trajectory INTERFACE ssc::base)
