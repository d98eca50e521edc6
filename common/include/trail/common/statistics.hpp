#pragma once
/// Order statistics over samples, one definition for every report.

#include <vector>

namespace trail::common {

/// The median: the middle value, or the mean of the two middle values of an
/// even count; `if_empty` for no samples.
double Median(std::vector<double> values, double if_empty = 0.0);

/// The q-quantile (q in [0, 1]) by linear interpolation between order
/// statistics (type 7 of Hyndman and Fan, R's and NumPy's default);
/// between a finite value and an infinity it is the infinity;
/// `if_empty` for no samples.
double Quantile(std::vector<double> values, double q, double if_empty = 0.0);

/// The arithmetic mean; `if_empty` for no samples.
double Mean(const std::vector<double>& values, double if_empty = 0.0);

}  // namespace trail::common
