#pragma once
// Residence-time distribution of a liquid by the frozen-flow method: a passive tracer pulse fed
// at the inlet faces is carried by a steady (time-averaged) liquid flux field until it has left
// through the outlet faces. In the mill the flow is steady in the mean after a fraction of a
// second while the suspension stays tens of seconds (V / Q): the tracer cannot ride the
// simulated flow itself, so it rides its mean (docs/mill.md). Without a model of turbulent
// dispersion the spread of the distribution is the mean flow's and first-order upwind's.
//
// Per cell, with V the mean liquid volume and F the mean liquid volume flux through each face,
//    V dc/dt = sum over the faces F enters by of F (c_upwind - c),
// explicit in time with dt = cfl * min V / (the flux entering the cell): c stays in [0, 1]
// whatever the mean flux's divergence (the window's start and end states differ a little, near
// the free surface), and where the flux is divergence-free it is the conservative upwind scheme,
// whose pulse leaves with the mean time V_total / Q of steady flow (Danckwerts). Cells holding
// less than `min_fraction` of their volume in liquid take no part (the air above the surface).
// The pulse is one step of c = 1 at the feed's faces; liquid entering through any other boundary
// face (backflow at an outlet: the mill's screen breathes at 50 times its net flow) brings the mix
// of what leaves through the outlets in that step (a well-mixed outside of no volume): fresh
// liquid there would dilute the tracer and shorten its mean. E(t) is the net tracer flux out through
// the outlets over what entered; for a divergence-free flux its mean is the volume downstream of the
// feed (`reached_volume`, the outlets' mix counting as downstream) over Q. Whatever is left inside when the run stops (`tail`) is booked as leaving with the
// decay time of the content over the last checks (an exponential tail).

#include <array>
#include <string>
#include <vector>

#include "core/field.hpp"
#include "core/grid.hpp"

namespace slurry {

struct ResidenceTimeInput {
  ConstView flux[3];        // mean liquid volume flux through each face [m^3/s], > 0 along +d
  ConstView volume;         // mean liquid volume of each cell [m^3]
  ConstView cell_volume;    // each cell's whole volume [m^3] (for min_fraction); solid cells 0
  std::array<bool, 6> feed{};  // the boundary faces (x_lo, x_hi, ...) the pulse enters by
  double min_fraction = 1e-2;
  double cfl = 0.9;
  double tail = 1e-4;       // stop when less than this share of the pulse is left inside ...
  double t_max_factor = 50; // ... or at this many nominal times V / Q
  long max_steps = 20000000;
  // Make the flux divergence-free in the taking cells first (the least change: a Poisson solve,
  // psi = 0 on the outlets). A window's mean of an unsteady flow is not quite (the cells that
  // filled or emptied over it); without it the tracer's mass drifts with that divergence.
  // An outlet is a whole face of the grid; its faces that no flux crossed over the window (a
  // wall's part of that face, a one-way outlet's faces that stayed closed) are walls for the
  // correction, so that it sends nothing in through them; a cell on two open outlet faces shares
  // its boundary conductance equally between them (the least change only where the two are
  // equal; the divergence vanishes either way).
  bool project = true;
};

struct ResidenceTime {
  std::vector<double> t, E;  // samples of the distribution [s], [1/s] (integrating to `recovered`)
  double nominal = 0;        // V_total / Q_in [s]
  double mean = 0;           // the first moment of E over what came out [s]
  double variance = 0;       // [s^2]
  double recovered = 0;      // the pulse's share that left through the outlets (with the tail)
  double tail_left = 0;      // the share inside at the stop, booked with the tail's decay time
  double tail_time = 0;      // that decay time [s]
  double q_in = 0;           // the liquid's mean inflow through the feed [m^3/s]
  double dt = 0;
  long steps = 0;
  bool projected = false, projection_converged = false;
  double divergence_before = 0;  // sum over the cells of |div F| over the sum of |F| on the faces
  double correction = 0;         // the projection's sum of |dF| over the same
  double divergence_after = 0;   // sum of |div F| after it, over the same
  long cells_dropped = 0;        // taking cells not connected to an outlet
  double reached_volume = 0;     // the taking cells' liquid volume downstream of the feed [m^3]
  double backflow = 0;           // liquid flux coming in through the outlets [m^3/s]
  std::string message;       // how it stopped
};

ResidenceTime residence_time(const Grid& grid, const ResidenceTimeInput& in);

}  // namespace slurry
