// Textons (Leung & Malik 2001): filter-bank responses per pixel, a k-means dictionary of response vectors,
// and an image's descriptor as the normalized histogram of nearest-texton labels over the shape's pixels.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "procspace/features/image.hpp"

namespace procspace {

// The bank "lm-small-20", applied to the grey image scaled to [0, 1] (cv::filter2D, replicated border):
//  - first and second derivatives of an elongated Gaussian (sigma_x = 3 sigma_y) at sigma_y in {1, 2} and
//    4 orientations (0, 45, 90, 135 degrees): 16 filters, each zero mean with unit L1 norm;
//  - Laplacian of Gaussian at sigma in {1, 2, 4}: 3 filters, zero mean, unit L1 norm;
//  - Gaussian at sigma 2: 1 filter, unit sum.
// Responses are contrast normalized per pixel, F <- F log(1 + |F| / 0.03) / |F| (Malik et al. 2001).
inline constexpr const char* kFilterBankName = "lm-small-20";
inline constexpr int kFilterCount = 20;

// #pixels by kFilterCount responses (row-major, pixel order row-major top row first) of a 1-channel image.
// Throws Error for an empty or multi-channel image.
std::vector<float> filter_responses(const Image& grey);

struct TextonDictionary {
  std::string filter_bank = kFilterBankName;
  int filters = kFilterCount;
  std::vector<float> centers;  // count() by filters, row-major
  std::string source;          // what it was learned from, e.g. "trees spec 0123abcd, 24 renders, seed 7"

  int count() const { return filters > 0 ? static_cast<int>(centers.size()) / filters : 0; }
  // Throws ValidationError: unknown bank, filter count, empty or ragged centers, NaN/inf.
  void validate() const;
};

struct TextonOptions {
  int textons = 32;             // k of k-means
  uint64_t seed = 7;            // cv::kmeans (k-means++ start) and the pixel subsampling
  int pixels_per_image = 2000;  // responses drawn (without replacement) from each training image's shape
  int attempts = 3;             // cv::kmeans restarts; the most compact is kept
  int threshold = 1;            // pixels of the mask >= threshold belong to the shape
  void validate() const;        // throws Error naming the bad field
};

// k-means (cv::kmeans, k-means++ start, RNG seeded from options.seed) over responses of the shape pixels of
// each (grey, mask) training pair. Deterministic. Throws Error when fewer pixels than textons are given.
TextonDictionary learn_textons(const std::vector<Image>& greys, const std::vector<Image>& masks,
                               const TextonOptions& options, const std::string& source);

// Normalized histogram (dictionary.count() values) of the nearest texton (Euclidean) of each pixel with
// mask >= threshold; all zeros when the mask is empty. Throws Error when sizes differ.
std::vector<float> texton_histogram(const Image& grey, const Image& mask, const TextonDictionary& dictionary,
                                    int threshold = 1);

// JSON {"format": "procspace-textons", "version": 1, "filter_bank", "filters", "textons", "source",
// "centers": [[...], ...]}. Writing is atomic; reading validates and throws FormatError / IoError.
inline constexpr int kTextonJsonVersion = 1;
void write_texton_dictionary(const TextonDictionary& dictionary, const std::string& path);
TextonDictionary read_texton_dictionary(const std::string& path);

}  // namespace procspace
