#pragma once
// Ghia, Ghia & Shin (1982), "High-Re solutions for incompressible flow using the Navier-Stokes
// equations and a multigrid method", J. Comput. Phys. 48, 387-411, Tables I and II: the
// lid-driven unit cavity (lid at y = 1 moving in +x at speed 1), u along the vertical centreline
// x = 0.5 and v along the horizontal centreline y = 0.5, at their 17 points, for Re = 100 and 1000.

#include <array>

namespace slurry::ghia1982 {

constexpr std::array<double, 17> y = {1.0000, 0.9766, 0.9688, 0.9609, 0.9531, 0.8516, 0.7344, 0.6172, 0.5000,
                                      0.4531, 0.2813, 0.1719, 0.1016, 0.0703, 0.0625, 0.0547, 0.0000};
constexpr std::array<double, 17> u_re100 = {1.00000,  0.84123,  0.78871,  0.73722,  0.68717,  0.23151,
                                            0.00332,  -0.13641, -0.20581, -0.21090, -0.15662, -0.10150,
                                            -0.06434, -0.04775, -0.04192, -0.03717, 0.00000};
constexpr std::array<double, 17> u_re1000 = {1.00000,  0.65928,  0.57492,  0.51117,  0.46604,  0.33304,
                                             0.18719,  0.05702,  -0.06080, -0.10648, -0.27805, -0.38289,
                                             -0.29730, -0.22220, -0.20196, -0.18109, 0.00000};
constexpr std::array<double, 17> x = {1.0000, 0.9688, 0.9609, 0.9531, 0.9453, 0.9063, 0.8594, 0.8047, 0.5000,
                                      0.2344, 0.2266, 0.1563, 0.0938, 0.0781, 0.0703, 0.0625, 0.0000};
constexpr std::array<double, 17> v_re100 = {0.00000,  -0.05906, -0.07391, -0.08864, -0.10313, -0.16914,
                                            -0.22445, -0.24533, 0.05454,  0.17527,  0.17507,  0.16077,
                                            0.12317,  0.10890,  0.10091,  0.09233,  0.00000};
constexpr std::array<double, 17> v_re1000 = {0.00000,  -0.21388, -0.27669, -0.33714, -0.39188, -0.51550,
                                             -0.42665, -0.31966, 0.02526,  0.32235,  0.33075,  0.37095,
                                             0.32627,  0.30353,  0.29012,  0.28124,  0.00000};

}  // namespace slurry::ghia1982
