# The setter learner (judge + RealNVP setter training) is built by the setter issue on top of
# common/models and common/dds; nothing is built here yet.
