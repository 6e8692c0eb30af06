add_library(slurry_solvers STATIC scalar_advection.cpp multigrid.cpp multigrid_setup.cpp sparse_ldlt.cpp face_projection.cpp
            ns_stepper.cpp ns_bcg.cpp vof_advection.cpp
            granular_stepper.cpp velocity_solve_bc.cpp chute_stepper.cpp mill_stepper.cpp residence_time.cpp)
target_link_libraries(slurry_solvers PUBLIC slurry_core slurry_kernels PRIVATE Eigen3::Eigen)
