add_library(embank_solver
  src/particles.cpp
  src/neighbors.cpp
  src/mps_elastic.cpp
  src/motion.cpp
  src/simulation.cpp
  src/drucker_prager.cpp
  src/material.cpp
  src/contact.cpp
  src/strength_reduction.cpp)
target_include_directories(embank_solver PUBLIC include)
target_link_libraries(embank_solver
  PUBLIC embank_core embank_lattice Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE embank_seismic embank_warnings embank_tuning)
add_subdirectory(tests)
