# Kernels are header-only: pure per-cell inline functions, launched by solvers.
add_library(slurry_kernels INTERFACE)
target_link_libraries(slurry_kernels INTERFACE slurry_flags)
