# Benchmark executables: build/bin/bench_*. Each prints CSV and writes it with its chart (PNG).
function(slurry_bench name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE slurry_app)
  target_compile_definitions(${name} PRIVATE SLURRY_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

slurry_bench(bench_parallel)
