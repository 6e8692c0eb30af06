add_library(slurry_core STATIC
  field.cpp parallel.cpp boundary.cpp scene.cpp atomic_file.cpp snapshot.cpp diagnostics.cpp progress.cpp
  perturbation.cpp profile.cpp toml_nesting.cpp window_rate.cpp)
target_link_libraries(slurry_core PUBLIC slurry_flags tomlplusplus::tomlplusplus PRIVATE HDF5::HDF5)
