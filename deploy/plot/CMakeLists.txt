# plot_metrics: PNG learning curves from metrics JSON lines (OpenCV drawing).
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

# plot_curriculum: the setter's density snapshots as heat maps with the env's valid region.
add_executable(plot_curriculum plot_curriculum.cc)
target_link_libraries(plot_curriculum
  PRIVATE ssc::plot ssc::process ssc::env opencv_core opencv_imgproc opencv_imgcodecs ssc_warnings ssc_arch)
