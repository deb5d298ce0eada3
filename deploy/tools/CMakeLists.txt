# deploy/tools: the executables an operator runs beside the processes, and their small libraries.
#   dds_probe        checks DDS discovery and throughput between hosts (common/dds/README.md)
#   ssc_monitor      every process of an experiment, live, from the status heartbeats
#   plot_metrics     PNG curves from metrics JSON lines
#   plot_curriculum  the setter's density snapshots as heat maps with the env's valid region
#   solver_eval      eval success of solver checkpoints on the env's eval goals (the actor's
#                    policy and eval loop, no DDS)
# The plot tools link common/base (config, flags) and OpenCV, never DDS.

# Synthetic, verifiable samples (shared by dds_probe, tests and the transport benchmark).
add_library(ssc_dds_synthetic synthetic.cc)
add_library(ssc::dds_synthetic ALIAS ssc_dds_synthetic)
target_include_directories(ssc_dds_synthetic PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_dds_synthetic PUBLIC ssc::dds PRIVATE ssc_warnings ssc_arch)

add_executable(dds_probe dds_probe.cc)
target_link_libraries(dds_probe PRIVATE ssc::dds ssc::dds_synthetic ssc::env_spec ssc::base ssc_warnings ssc_arch)

# The monitor's table (unit-tested) and the monitor.
add_library(ssc_monitor_table monitor_table.cc)
add_library(ssc::monitor_table ALIAS ssc_monitor_table)
target_include_directories(ssc_monitor_table PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_monitor_table PUBLIC ssc::peer_status PRIVATE ssc_warnings ssc_arch)

add_executable(ssc_monitor ssc_monitor.cc)
target_link_libraries(ssc_monitor PRIVATE ssc::monitor_table ssc::peer_status ssc::dds ssc::base ssc_warnings ssc_arch)

# The metrics and density file readers of the plot tools (unit-tested).
add_library(ssc_plot
  density_file.cc
  metrics_file.cc
)
add_library(ssc::plot ALIAS ssc_plot)
target_include_directories(ssc_plot PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_plot
  PUBLIC ssc::base
  PRIVATE ssc_warnings ssc_arch)

add_executable(plot_metrics plot_metrics.cc)
target_link_libraries(plot_metrics
  PRIVATE ssc::plot ssc::base opencv_core opencv_imgproc opencv_imgcodecs ssc_warnings ssc_arch)

add_executable(plot_curriculum plot_curriculum.cc)
target_link_libraries(plot_curriculum
  PRIVATE ssc::plot ssc::base ssc::env opencv_core opencv_imgproc opencv_imgcodecs ssc_warnings ssc_arch)

add_executable(solver_eval solver_eval.cc)
target_link_libraries(solver_eval PRIVATE ssc::actor ssc::base ssc::env ssc::nn ssc_warnings ssc_arch)
