# Benchmark executables: build/bin/bench_*. Each prints CSV and writes it with its chart (PNG).
function(slurry_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE slurry_app)
  target_compile_definitions(${name} PRIVATE SLURRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

slurry_bench(bench_parallel bench_parallel.cpp)
slurry_bench(bench_poisson bench_poisson.cpp hypre_peer.cpp)
slurry_bench(bench_cavity bench_cavity.cpp)
target_link_libraries(bench_poisson PRIVATE Eigen3::Eigen)

# hypre (a peer, optional): Debian's libhypre-dev, built with MPI.
find_library(HYPRE_LIBRARY NAMES HYPRE)
find_path(HYPRE_INCLUDE_DIR HYPRE.h PATH_SUFFIXES hypre)
# MPI only with hypre: ParaView's packages bring Open MPI's runtime without its headers, and
# FindMPI then fails the whole configure on the missing include directory.
if(HYPRE_LIBRARY AND HYPRE_INCLUDE_DIR)
  find_package(MPI COMPONENTS C CXX)
endif()
if(HYPRE_LIBRARY AND HYPRE_INCLUDE_DIR AND MPI_C_FOUND AND MPI_CXX_FOUND)
  message(STATUS "bench_poisson: hypre peer from ${HYPRE_LIBRARY}")
  target_compile_definitions(bench_poisson PRIVATE SLURRY_HAVE_HYPRE)
  target_include_directories(bench_poisson PRIVATE ${HYPRE_INCLUDE_DIR})
  target_link_libraries(bench_poisson PRIVATE ${HYPRE_LIBRARY} MPI::MPI_CXX MPI::MPI_C)
else()
  message(STATUS "bench_poisson: no hypre (apt-get install libhypre-dev for the peer)")
endif()
