// Constants of the Farneback flow, computed as OpenCV computes them: the polynomial-expansion
// Gaussian and its inverse Gram terms, Gaussian blur kernels, and bilinear resize taps.
#pragma once

#include <cstdint>
#include <vector>

#include "kernels/common/linear_taps.h"

namespace irtrack {

// g, xg, xxg for x = 0..n (symmetric halves) and ig = {ig11, ig03, ig33, ig55}.
void farneback_poly_setup(int n, double sigma, std::vector<float>* g, std::vector<float>* xg,
                          std::vector<float>* xxg, double ig[4]);

// Half of a symmetric Gaussian kernel (k[0] the centre, k[1..r]) of odd size `ksize`, as
// cv::getGaussianKernel(ksize, sigma, CV_32F) (fixed binomial tables for sigma <= 0, ksize <= 7).
std::vector<float> gaussian_kernel_half(int ksize, double sigma);

// The Gaussian window of FarnebackUpdateFlow_GaussianBlur: sigma = m * 0.3, k[0..m].
std::vector<float> farneback_window_kernel(int m);

}  // namespace irtrack
