#pragma once
// The mean rate of a cumulative quantity over a time window (a shaft's work W(t) gives the mean
// power), with two measures of how steady it is there: the drift between the window's halves
// and the standard error of the mean from batch means. The quantity is booked per step, so it is
// linear between rows (the rate constant over a step) and the window's ends are interpolated.

#include <vector>

namespace slurry {

struct WindowRate {
  double mean = 0;       // (W(t1) - W(t0)) / (t1 - t0) [unit of W per s]
  double drift = 0;      // (second half's mean - first half's mean) / |mean| [1]; 0 when mean = 0
  double batch_sem = 0;  // standard error of the mean over `batches` equal batches, / |mean| [1]
};

// t: the rows' times, increasing; W: the cumulative quantity at them. [t0, t1] inside [t.front(),
// t.back()], t1 > t0, batches >= 2. The batch-means error assumes batches longer than the rate's
// correlation time; a drift inflates it (it is then the spread of a trend, not of noise).
WindowRate window_rate(const std::vector<double>& t, const std::vector<double>& W, double t0, double t1, int batches);

}  // namespace slurry
