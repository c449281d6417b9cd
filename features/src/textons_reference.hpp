// filter_responses the plain way, a cv::filter2D call a filter, which filter_responses must equal bit for bit
// (it shares each image's forward DFT between the filters of one size); for tests and benches.
#pragma once
#include <vector>

#include "procspace/features/image.hpp"

namespace procspace {

std::vector<float> filter_responses_by_filter2d(const Image& grey);

}  // namespace procspace
