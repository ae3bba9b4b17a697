#pragma once
// Means with standard errors from block averages: the steady interval is cut into equal
// blocks, each block gives one value, and the spread of the block values gives the error.
// Correlations shorter than a block are thereby accounted for.
#include <span>

namespace granseg {

struct MeanWithError {
  double mean = 0.0;
  double standard_error = 0.0;  // sample standard deviation of the blocks / sqrt(blocks)
};

MeanWithError block_mean(std::span<const double> block_values);

}  // namespace granseg
