// SPDX-License-Identifier: Apache-2.0
#include "drr/common/trig.hpp"

#include <cmath>

namespace drr {
namespace {

constexpr double radians_per_degree = 3.14159265358979323846 / 180.0;

// Horner's rule on t2, highest coefficient first: c[0] t2^(n-1) + ... + c[n-1].
template <int n>
double horner(const double (&c)[n], double t2) {
    double p = c[0];
    for (int k = 1; k < n; ++k) p = p * t2 + c[k];
    return p;
}

// Taylor series on [0, pi/4]; the first omitted terms are far below an ulp there
// (sin: t^21/21! < 2e-22; cos: t^22/22! < 2e-23).
constexpr double sin_terms[9] = {-1.0 / 121645100408832000.0, 1.0 / 355687428096000.0, -1.0 / 1307674368000.0,
                                 1.0 / 6227020800.0,          -1.0 / 39916800.0,      1.0 / 362880.0,
                                 -1.0 / 5040.0,               1.0 / 120.0,            -1.0 / 6.0};  // -1/19! .. -1/3!
constexpr double cos_terms[9] = {1.0 / 2432902008176640000.0, -1.0 / 6402373705728000.0, 1.0 / 20922789888000.0,
                                 -1.0 / 87178291200.0,        1.0 / 479001600.0,         -1.0 / 3628800.0,
                                 1.0 / 40320.0,               -1.0 / 720.0,              1.0 / 24.0};  // 1/20! .. 1/4!

double sin_near_zero(double t) {
    const double t2 = t * t;
    return t + t * (t2 * horner(sin_terms, t2));
}

// 1 - t^2/2 + t^4 p(t^2), the small terms summed first.
double cos_near_zero(double t) {
    const double t2 = t * t;
    return 1.0 + t2 * (t2 * horner(cos_terms, t2) - 0.5);
}

}  // namespace

void sin_cos_degrees(double degrees, double *sine, double *cosine) {
    // sin is odd and cos even: work on |degrees|, exactly.
    const bool negative = degrees < 0.0;
    double r = std::fmod(negative ? -degrees : degrees, 360.0);  // exact, in [0, 360)
    // The quadrant and the angle within it: each subtraction is exact (Sterbenz:
    // r lies within a factor of two of the multiple of 90 taken off).
    int quadrant = 0;
    if (r >= 270.0) {
        quadrant = 3;
        r -= 270.0;
    } else if (r >= 180.0) {
        quadrant = 2;
        r -= 180.0;
    } else if (r >= 90.0) {
        quadrant = 1;
        r -= 90.0;
    }
    // r in [0, 90): at most 45 degrees from 0 or from 90 (90 - r is exact for r
    // in (45, 90)).
    double s, c;
    if (r <= 45.0) {
        const double t = r * radians_per_degree;
        s = sin_near_zero(t);
        c = cos_near_zero(t);
    } else {
        const double t = (90.0 - r) * radians_per_degree;
        s = cos_near_zero(t);
        c = sin_near_zero(t);
    }
    // A NaN (from a NaN or an infinity) matched no quadrant and passes through
    // the polynomials.
    double out_s = s, out_c = c;
    switch (quadrant) {
        case 1:
            out_s = c;
            out_c = -s;
            break;
        case 2:
            out_s = -s;
            out_c = -c;
            break;
        case 3:
            out_s = -c;
            out_c = s;
            break;
        default: break;
    }
    // + 0.0 turns a negative zero into +0 (cos 90 is 0, not -0); it changes no other value.
    *sine = (negative ? -out_s : out_s) + 0.0;
    *cosine = out_c + 0.0;
}

}  // namespace drr
