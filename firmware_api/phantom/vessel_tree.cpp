// SPDX-License-Identifier: Apache-2.0
#include "phantom/vessel_tree.hpp"

#include <cmath>

namespace drr::phantom::detail {

namespace {

// SplitMix64: tiny, and unlike std::uniform_real_distribution specified bit for bit.
class Random {
public:
    explicit Random(std::uint64_t seed) : state_(seed) {}
    double uniform(double lo, double hi) { return lo + (hi - lo) * double(next() >> 11) * 0x1.0p-53; }

private:
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    std::uint64_t state_;
};

// A unit vector perpendicular to d (|d| = 1), at angle phi around it.
Vec3 perpendicular(Vec3 d, double phi) {
    const Vec3 helper = std::fabs(d.y) < 0.9 ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
    const Vec3 e1 = normalized(cross(d, helper));
    const Vec3 e2 = cross(d, e1);
    return e1 * std::cos(phi) + e2 * std::sin(phi);
}

struct Grower {
    const std::function<bool(Vec3)> &inside;
    Random random;
    Vec3 hilum;
    std::vector<Tube> tubes;

    void grow(Vec3 start, Vec3 dir, double length, double radius, int generations_left) {
        // Shorten until the branch fits in the lung.
        Vec3 end;
        bool fits = false;
        for (int attempt = 0; attempt < 4 && !fits; ++attempt, length *= 0.6) {
            end = start + dir * length;
            fits = inside(end) && inside(start + dir * (0.5 * length));
        }
        if (!fits) return;
        const double end_radius = 0.85 * radius;
        tubes.push_back(make_tube(start, end, radius, end_radius));
        if (generations_left <= 1) return;

        // Two children, on opposite sides of the parent, 17-34 degrees off it, leaning away from
        // the hilum so the tree spreads toward the periphery.
        const Vec3 outward = normalized(end - hilum);
        const double phi = random.uniform(0.0, 6.283185307179586);
        for (int c = 0; c < 2; ++c) {
            const double angle = random.uniform(0.30, 0.60);
            const Vec3 side = perpendicular(dir, phi + 3.141592653589793 * c);
            const Vec3 child = normalized(dir * std::cos(angle) + side * std::sin(angle) + outward * 0.25);
            grow(end, child, length * random.uniform(0.7, 0.85), 0.85 * end_radius, generations_left - 1);
        }
    }
};

}  // namespace

std::vector<Tube> grow_vessel_tree(const TreeSpec &spec, const std::function<bool(Vec3)> &inside) {
    Grower g{inside, Random(spec.seed), spec.root, {}};
    for (const Vec3 &d : spec.primaries) g.grow(spec.root, normalized(d), spec.length, spec.radius, spec.generations);
    return std::move(g.tubes);
}

}  // namespace drr::phantom::detail
