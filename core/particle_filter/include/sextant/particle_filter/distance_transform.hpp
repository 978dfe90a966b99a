#pragma once
// Exact squared Euclidean distance transform of a binary grid (Felzenszwalb & Huttenlocher,
// "Distance Transforms of Sampled Functions", Theory of Computing 8, 2012: the 1D lower
// envelope of parabolas, Algorithm DT(f) of section 2.1, applied to columns then rows).
// Runs once per map load (O(width*height)); not on the per-scan path.
#include <cstdint>
#include <span>
#include <vector>

namespace sextant::particle_filter {

// 1D transform, Algorithm DT(f): d[q] = min_p ((q - p)^2 + f[p]) for q in [0, n).
// f may hold +inf ("no obstacle here"); if every f is +inf, d is +inf everywhere.
// v must hold n ints and z n + 1 floats (scratch).
void distance_transform_1d(const float* f, int n, float* d, int* v, float* z) noexcept;

// 2D: returns out[i] = squared distance [cells^2] from cell i to the centre of the nearest cell
// with obstacle[i] != 0 (+inf when the grid has no obstacle); row-major width*height.
[[nodiscard]] std::vector<float> squared_distance_transform_2d(
    std::span<const std::uint8_t> obstacle, int width, int height);

}  // namespace sextant::particle_filter
