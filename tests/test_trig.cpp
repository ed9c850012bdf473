// SPDX-License-Identifier: Apache-2.0
// The library's own sine and cosine in degrees (lib/drr/common/trig.hpp): exact where the answer
// is, close to the true value everywhere, and the symmetries the rotations rely on.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "drr/common/trig.hpp"

namespace {

struct SinCos {
    double s, c;
};

SinCos of(double degrees) {
    SinCos r{};
    drr::sin_cos_degrees(degrees, &r.s, &r.c);
    return r;
}

}  // namespace

TEST_CASE("sin_cos_degrees: exact at every multiple of 90 degrees, whatever the turn") {
    for (int turn = -3; turn <= 3; ++turn) {
        const double base = 360.0 * turn;
        CHECK(of(base).s == 0.0);
        CHECK(of(base).c == 1.0);
        CHECK(of(base + 90.0).s == 1.0);
        CHECK(of(base + 90.0).c == 0.0);
        CHECK(of(base + 180.0).s == 0.0);
        CHECK(of(base + 180.0).c == -1.0);
        CHECK(of(base + 270.0).s == -1.0);
        CHECK(of(base + 270.0).c == 0.0);
    }
}

TEST_CASE("sin_cos_degrees: within 1e-15 of a long-double reference from -720 to 720 degrees (2.5e-15 where long double is double)") {
    const long double pi = 3.141592653589793238462643383279502884L;
    double worst = 0.0;
    int count = 0;
    for (double d = -720.0; d <= 720.0; d += 0.0137) {
        // The reference on the exactly reduced angle (fmod is exact), so that it does not carry
        // the rounding of a large argument in radians.
        const long double radians = (long double)std::fmod(d, 360.0) * pi / 180.0L;
        const SinCos r = of(d);
        worst = std::fmax(worst, double(std::fabs((long double)r.s - std::sin(radians))));
        worst = std::fmax(worst, double(std::fabs((long double)r.c - std::cos(radians))));
        ++count;
    }
    // Where long double is double (armhf) the reference's own radians carry up to about 1e-15.
    const double tolerance = std::numeric_limits<long double>::digits > 53 ? 1e-15 : 2.5e-15;
    CHECK(count > 100000);
    CHECK(worst < tolerance);
    MESSAGE("largest difference from the reference: " << worst);
}

TEST_CASE("sin_cos_degrees: odd and even exactly, sin^2 + cos^2 = 1 to rounding") {
    for (double d = 0.0; d < 400.0; d += 0.731) {
        const SinCos plus = of(d), minus = of(-d);
        CHECK(minus.s == -plus.s);
        CHECK(minus.c == plus.c);
        CHECK(std::fabs(plus.s * plus.s + plus.c * plus.c - 1.0) < 1e-15);
    }
    // Angles of a few bits, whose complement 90 - d is exact: sin(90 - d) is then cos(d)'s polynomial.
    for (int k = 0; k < 360; ++k) {  // d < 45: at 45 both sides take the same branch
        const double d = 0.125 * k;
        CHECK(of(90.0 - d).s == of(d).c);
        CHECK(of(90.0 - d).c == of(d).s);
    }
}

TEST_CASE("sin_cos_degrees: a NaN or an infinity gives NaNs") {
    const double bad[3] = {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
    for (double d : bad) {
        const SinCos r = of(d);
        CHECK(std::isnan(r.s));
        CHECK(std::isnan(r.c));
    }
}
