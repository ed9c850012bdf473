// SPDX-License-Identifier: Apache-2.0
#pragma once
// Helpers for tests that drive the library through drr.h.
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "config_support.hpp"
#include "drr/drr.h"

namespace drr::test {

inline constexpr double nan_value = std::numeric_limits<double>::quiet_NaN();
inline constexpr double inf_value = std::numeric_limits<double>::infinity();

// The features this build of the library holds (drr_compiled_features()): a feature-trimmed build
// (DRR_WITH_* OFF) skips the test cases that need a feature it left out, decorated with
// `* needs(...)`; test_features.cpp checks what it answers instead.
inline bool compiled(uint32_t features) { return (drr_compiled_features() & features) == features; }
inline doctest::skip needs(uint32_t features) { return doctest::skip(!compiled(features)); }

// For cases that need a way to render but not a given one: the first of Siddon, trilinear and
// light field that the build holds, as a feature bit and as a method.
inline uint32_t first_render_feature() {
    for (uint32_t f : {DRR_FEATURE_SIDDON, DRR_FEATURE_TRILINEAR, DRR_FEATURE_LIGHTFIELD})
        if (compiled(f)) return f;
    return 0;
}
inline int32_t method_of(uint32_t feature) {
    return feature == DRR_FEATURE_SIDDON      ? DRR_METHOD_SIDDON
           : feature == DRR_FEATURE_TRILINEAR ? DRR_METHOD_TRILINEAR
                                              : DRR_METHOD_LIGHTFIELD;
}

// The ray casters of this build (Siddon, trilinear: those that need no slab), as feature bits and
// as methods; cases that hold for either run with each the build has.
inline uint32_t ray_cast_features() { return drr_compiled_features() & (DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR); }
inline std::vector<int32_t> ray_cast_methods() {
    std::vector<int32_t> methods;
    for (uint32_t f : {DRR_FEATURE_SIDDON, DRR_FEATURE_TRILINEAR})
        if (compiled(f)) methods.push_back(method_of(f));
    return methods;
}
inline doctest::skip needs_a_ray_caster() { return doctest::skip(ray_cast_features() == 0); }

// 64-byte aligned memory for a context, freed with the object.
struct ContextMemory {
    void *bytes = nullptr;
    std::size_t size = 0;
    drr_context *ctx = nullptr;

    explicit ContextMemory(const drr_config &cfg) {
        size = drr_context_size(&cfg);
        REQUIRE(size > 0);
        bytes = std::aligned_alloc(DRR_CONTEXT_ALIGNMENT, (size + 63) / 64 * 64);
        REQUIRE(drr_context_init(bytes, size, &cfg, &ctx) == DRR_OK);
    }
    ~ContextMemory() { std::free(bytes); }
    ContextMemory(const ContextMemory &) = delete;
    ContextMemory &operator=(const ContextMemory &) = delete;

    std::vector<unsigned char> snapshot() const {
        const auto *p = static_cast<const unsigned char *>(bytes);
        return std::vector<unsigned char>(p, p + size);
    }
};

// A textured int16 HU phantom: water-like ellipsoid with bone-like and lung-like parts in air.
inline std::vector<int16_t> textured_phantom(int n) {
    std::vector<int16_t> v(static_cast<std::size_t>(n) * n * n, -1000);
    const double c = 0.5 * (n - 1);
    for (int k = 0; k < n; ++k)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i) {
                const double x = (i - c) / c, y = (j - c) / c, z = (k - c) / c;
                if (x * x + 0.6 * y * y + 1.4 * z * z >= 0.8) continue;
                int hu = 40 + (i * 7 + j * 13 + k * 3) % 60;
                if ((x - 0.3) * (x - 0.3) + z * z < 0.04) hu = 900;
                if ((x + 0.35) * (x + 0.35) + 0.5 * y * y + z * z < 0.08) hu = -800;
                v[(static_cast<std::size_t>(k) * n + j) * n + i] = int16_t(hu);
            }
    return v;
}

// Another patient on the same grid, unlike textured_phantom in every part: a flat box of a trunk
// (soft tissue with its own texture), a bone column along y behind its centre, one lung-like box
// in front and off to one side, a bone plate across the top.
inline std::vector<int16_t> box_patient(int n) {
    std::vector<int16_t> v(static_cast<std::size_t>(n) * n * n, -1000);
    const auto fill = [&](int i0, int i1, int j0, int j1, int k0, int k1, int hu) {
        for (int k = k0; k < k1; ++k)
            for (int j = j0; j < j1; ++j)
                for (int i = i0; i < i1; ++i)
                    v[(static_cast<std::size_t>(k) * n + j) * n + i] =
                        int16_t(hu < 0 ? hu : hu + (i * 5 + j * 3 + k * 11) % 45);
    };
    fill(n / 8, n - n / 8, n / 6, n - n / 6, n / 4, n - n / 4, 20);            // trunk
    fill(n / 2 + 1, n / 2 + 4, n / 6, n - n / 6, n / 4 + 1, n / 4 + 5, 1100);  // column
    fill(n / 5, n / 2 - 2, n / 3, n - n / 4, n / 2, n - n / 4 - 1, -700);      // lung
    fill(n / 8, n - n / 8, n / 6, n / 6 + 2, n / 4, n - n / 4, 700);           // plate
    return v;
}

// Runs a call that must fail with `expected`, and checks that the context memory is byte for byte
// unchanged.
template <typename Call>
void expect_refused(const ContextMemory &mem, drr_status expected, const char *what, Call call) {
    const std::vector<unsigned char> before = mem.snapshot();
    const drr_status got = call();
    CHECK_MESSAGE(got == expected, std::string(what), ": got ", drr_status_string(got));
    CHECK_MESSAGE(before == mem.snapshot(), std::string(what), ": context changed");
}

// An output of a call that must be refused: filled with a byte pattern that no call writes, so
// that written() tells whether the call touched it.
template <typename T>
struct Unwritten {
    static constexpr unsigned char pattern = 0xA5;
    T value;

    Unwritten() { std::memset(&value, pattern, sizeof value); }
    bool written() const {
        const auto *p = reinterpret_cast<const unsigned char *>(&value);
        for (std::size_t i = 0; i < sizeof value; ++i)
            if (p[i] != pattern) return true;
        return false;
    }
};

inline drr_volume describe_volume(int n, double spacing, int32_t type, const void *voxels) {
    drr_volume vol;
    std::memset(&vol, 0, sizeof vol);
    vol.struct_size = sizeof vol;
    for (int a = 0; a < 3; ++a) {
        vol.dims[a] = n;
        vol.spacing_mm[a] = spacing;
        vol.origin_mm[a] = -0.5 * (n - 1) * spacing;
    }
    vol.voxel_type = type;
    vol.voxels = voxels;
    return vol;
}

inline const double *origin_point() {
    static const double zero[3] = {0.0, 0.0, 0.0};
    return zero;
}

// Light-field NCC registration of two views inside `slab_space`, after a Siddon coarse stage over
// `wide_space`: best-neighbour, two levels, firmness on; final steps `final_deg` / `final_mm`.
inline drr_register_params staged_register_params(const drr_search_space &slab_space,
                                                  const drr_search_space &wide_space, double final_deg,
                                                  double final_mm, int32_t max_evaluations,
                                                  int32_t coarse_max_evaluations) {
    drr_register_params p;
    std::memset(&p, 0, sizeof p);
    p.struct_size = sizeof p;
    p.measure = DRR_MEASURE_NCC;
    p.method = DRR_METHOD_LIGHTFIELD;
    p.views = 2;
    p.search = slab_space;
    for (int k = 0; k < 6; ++k) {
        p.initial_step[k] = k < 3 ? 2.0 : 4.0;
        p.final_step[k] = k < 3 ? final_deg : final_mm;
    }
    p.optimizer = DRR_OPTIMIZER_BEST_NEIGHBOUR;
    p.levels = 2;
    p.firmness = 1;
    p.max_evaluations = max_evaluations;
    p.coarse_method = DRR_METHOD_SIDDON;
    p.coarse_search = wide_space;
    p.coarse_max_evaluations = coarse_max_evaluations;
    return p;
}

}  // namespace drr::test
