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

struct SinCos_l {
    long double s, c;
};

// The reference: long double sin and cos of the angle reduced exactly in degrees to [0, 45]
// (fmod by 90 and the complement 90 - x are exact), so that it carries no rounding of a large
// argument in radians, then put back in its quadrant.
SinCos_l reference(double degrees) {
    const long double pi = 3.141592653589793238462643383279502884L;
    const double a = std::fabs(degrees);
    const int quadrant = int(std::fmod(a, 360.0) / 90.0);
    const double x = std::fmod(a, 90.0);
    long double s, c;
    if (x <= 45.0) {
        s = std::sin((long double)x * pi / 180.0L);
        c = std::cos((long double)x * pi / 180.0L);
    } else {
        s = std::cos((long double)(90.0 - x) * pi / 180.0L);
        c = std::sin((long double)(90.0 - x) * pi / 180.0L);
    }
    const long double qs[4] = {s, c, -s, -c}, qc[4] = {c, -s, -c, s};
    return {degrees < 0.0 ? -qs[quadrant] : qs[quadrant], qc[quadrant]};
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

TEST_CASE("sin_cos_degrees: within 2 ulp of a long-double reference from -720 to 720 degrees (where long double is wider)") {
    // In ulps of the reference's double. Where long double is double (armhf) the reference is no
    // better than the function, so there the bound is absolute.
    const bool wide = std::numeric_limits<long double>::digits > 53;
    double worst_ulps = 0.0, worst_absolute = 0.0;
    int count = 0;
    const auto measure = [&](double value, long double reference) {
        const double exact = double(reference);
        const double ulp = std::nextafter(std::fabs(exact), 2.0) - std::fabs(exact);
        const double error = double(std::fabs((long double)value - reference));
        worst_absolute = std::fmax(worst_absolute, error);
        if (exact != 0.0) worst_ulps = std::fmax(worst_ulps, error / ulp);
    };
    for (double d = -720.0; d <= 720.0; d += 0.0137) {
        const SinCos r = of(d);
        const SinCos_l ref = reference(d);
        measure(r.s, ref.s);
        measure(r.c, ref.c);
        ++count;
    }
    CHECK(count > 100000);
    MESSAGE("largest error: " << worst_ulps << " ulp, " << worst_absolute << " absolute");
    if (wide)
        CHECK(worst_ulps <= 2.0);
    else
        CHECK(worst_absolute < 2.5e-15);
}

TEST_CASE("sin_cos_degrees: huge angles reduce exactly, 45 degrees is within an ulp of its cosine") {
    // 1e20 and 1e300 are multiples of 360 plus what fmod leaves, exactly.
    const double huge[3] = {1e20, 1e300, -1e300};
    for (double d : huge) {
        const SinCos r = of(d), reduced = of(std::fmod(d, 360.0));
        CHECK(r.s == reduced.s);
        CHECK(r.c == reduced.c);
    }
    const SinCos at45 = of(45.0);
    CHECK(std::fabs(at45.s - at45.c) <= 2.3e-16);
    CHECK(std::fabs(at45.s - 0.70710678118654752) <= 1.2e-16);
}

TEST_CASE("sin_cos_degrees: no negative zeros at the multiples of 90") {
    for (int k = -8; k <= 8; ++k) {
        const SinCos r = of(90.0 * k);
        CHECK(!std::signbit(r.s == 0.0 ? r.s : 1.0));
        CHECK(!std::signbit(r.c == 0.0 ? r.c : 1.0));
    }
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
