# ssc::models: the paper's networks (appendix A) built from ssc::nn: solver ResNet+LSTM,
# setter RealNVP flow (and SetterNet, the actor's setter), judge, Wasserstein critic, Goal GAN,
# conditioning ResNet.
add_library(ssc_models
  extra_ops.cc
  layers.cc
  real_nvp.cc
  setter_models.cc
  setter_net.cc
  solver_net.cc
)
add_library(ssc::models ALIAS ssc_models)
target_include_directories(ssc_models PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(ssc_models
  PUBLIC ssc::nn ssc::base
  PRIVATE ssc_warnings ssc_arch)

ssc_config_table(ssc_models_keys SOURCES setter_models_keys.cc setter_net_keys.cc solver_net_keys.cc LIBS ssc::nn)
