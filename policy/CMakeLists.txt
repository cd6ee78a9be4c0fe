# FCL is private: the public headers show std, Eigen and bcm types only
# (PolicyGeometry holds its FCL objects behind a pimpl).
bcm_add_module(NAME policy
  SOURCES
    src/geometry.cc
    src/grid_planner.cc
    src/obstacle_map.cc
    src/policy.cc
    src/tracked_person.cc
  PUBLIC_DEPS bcm::cognition bcm::estimation Eigen3::Eigen
  PRIVATE_DEPS fcl)
