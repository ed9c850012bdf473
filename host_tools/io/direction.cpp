// SPDX-License-Identifier: Apache-2.0
#include "io/direction.hpp"

#include <cmath>

namespace drr::io {
namespace {

using Vec3 = std::array<double, 3>;

Vec3 column(const ct::Matrix3 &m, int c) { return {m[std::size_t(c)], m[std::size_t(3 + c)], m[std::size_t(6 + c)]}; }
double dot(const Vec3 &a, const Vec3 &b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 scaled(const Vec3 &a, double k) { return {k * a[0], k * a[1], k * a[2]}; }
Vec3 unit(const Vec3 &a) { return scaled(a, 1.0 / std::sqrt(dot(a, a))); }
Vec3 cross(const Vec3 &a, const Vec3 &b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// Gram-Schmidt in the order i, j, k; k keeps the side of the i-j plane it was on.
bool gram_schmidt(const ct::Matrix3 &m, ct::Matrix3 *out) {
    const Vec3 i = unit(column(m, 0));
    const Vec3 j_in = column(m, 1);
    const Vec3 j = unit({j_in[0] - dot(j_in, i) * i[0], j_in[1] - dot(j_in, i) * i[1], j_in[2] - dot(j_in, i) * i[2]});
    const Vec3 right_handed = cross(i, j);
    const Vec3 k = dot(column(m, 2), right_handed) < 0.0 ? scaled(right_handed, -1.0) : right_handed;
    for (int r = 0; r < 3; ++r) {
        (*out)[std::size_t(3 * r)] = i[std::size_t(r)];
        (*out)[std::size_t(3 * r + 1)] = j[std::size_t(r)];
        (*out)[std::size_t(3 * r + 2)] = k[std::size_t(r)];
    }
    return true;
}

}  // namespace

bool orthonormalise(const ct::Matrix3 &m, double tolerance, ct::Matrix3 *out) {
    for (double x : m)
        if (!std::isfinite(x)) return false;
    for (int p = 0; p < 3; ++p)
        for (int q = p; q < 3; ++q)
            if (std::abs(dot(column(m, p), column(m, q)) - (p == q ? 1.0 : 0.0)) > tolerance) return false;
    // Cosines within 1e-6 of 0 or +-1 are scanner rounding of an axis-aligned volume (0.5 um over
    // 500 mm): made exact, so that such a CT stays on the firmware's axis-aligned path.
    ct::Matrix3 snapped = m;
    for (double &x : snapped) {
        if (std::abs(x) <= 1e-6) x = 0.0;
        if (std::abs(std::abs(x) - 1.0) <= 1e-6) x = x > 0.0 ? 1.0 : -1.0;
    }
    return gram_schmidt(snapped, out);
}

}  // namespace drr::io
