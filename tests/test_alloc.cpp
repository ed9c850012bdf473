// No call after drr_context_init allocates: this binary replaces malloc, calloc, realloc,
// the aligned allocators and operator new, and counts every call made by any thread while
// counting is on.
#include <doctest/doctest.h>

#include <atomic>
#include <cerrno>
#include <limits>
#include <cstdlib>
#include <cstring>
#include <malloc.h>
#include <new>
#include <vector>

#include "api_support.hpp"

extern "C" {
void *__libc_malloc(size_t);
void *__libc_calloc(size_t, size_t);
void *__libc_realloc(void *, size_t);
void *__libc_memalign(size_t, size_t);
void __libc_free(void *);
}

namespace {

std::atomic<bool> counting{false};
// The compiler may drop a malloc/free or new/delete pair whose pointer goes nowhere; the control
// tests' pointers escape through this volatile, so their calls happen.
void *volatile escaped = nullptr;
std::atomic<long> heap_calls{0};

void note() {
    if (counting.load(std::memory_order_relaxed)) heap_calls.fetch_add(1, std::memory_order_relaxed);
}

// Counts the heap calls made while `work` runs.
template <typename Work>
long heap_calls_during(Work work) {
    heap_calls = 0;
    counting = true;
    work();
    counting = false;
    return heap_calls.load();
}

}  // namespace

extern "C" {
void *malloc(size_t n) {
    note();
    return __libc_malloc(n);
}
void *calloc(size_t n, size_t size) {
    note();
    return __libc_calloc(n, size);
}
void *realloc(void *p, size_t n) {
    note();
    return __libc_realloc(p, n);
}
void *memalign(size_t alignment, size_t n) {
    note();
    return __libc_memalign(alignment, n);
}
void *aligned_alloc(size_t alignment, size_t n) {
    note();
    return __libc_memalign(alignment, n);
}
int posix_memalign(void **out, size_t alignment, size_t n) {
    note();
    void *p = __libc_memalign(alignment, n);
    if (p == nullptr) return ENOMEM;
    *out = p;
    return 0;
}
void free(void *p) { __libc_free(p); }
}

void *operator new(size_t n) {
    note();
    if (void *p = __libc_malloc(n ? n : 1)) return p;
    throw std::bad_alloc();
}
void *operator new[](size_t n) { return operator new(n); }
void operator delete(void *p) noexcept { __libc_free(p); }
void operator delete[](void *p) noexcept { __libc_free(p); }
void operator delete(void *p, size_t) noexcept { __libc_free(p); }
void operator delete[](void *p, size_t) noexcept { __libc_free(p); }

using namespace drr::test;

namespace {

void malloc_in_every_thread() {
#pragma omp parallel num_threads(2)
    {
        void *p = std::malloc(32);
        if (p == escaped) std::abort();  // never: makes the pointer observable
        std::free(p);
    }
}

}  // namespace

TEST_CASE("The counter sees heap calls of this thread and of OpenMP's threads") {
    CHECK(heap_calls_during([] {
              escaped = std::malloc(16);
              std::free(escaped);
          }) == 1);
    CHECK(heap_calls_during([] {
              int *p = new int(3);
              escaped = p;
              delete p;
          }) == 1);
    CHECK(heap_calls_during([] {
              std::vector<int> v(100);
              escaped = v.data();
          }) == 1);
    const long in_team = heap_calls_during(malloc_in_every_thread);
    CHECK(in_team >= 2);
}

TEST_CASE("After init, no call allocates: set volume, set view, render, errors") {
    const int n = 40;
    const auto voxels = textured_phantom(n);
    for (int threads : {1, 2, 4}) {
        const drr_config cfg = make_config(threads, 3, 64, 48, DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR);
        const size_t size = drr_context_size(&cfg);
        void *memory = std::aligned_alloc(64, size);
        drr_context *ctx = nullptr;
        REQUIRE(drr_context_init(memory, size, &cfg, &ctx) == DRR_OK);

        const drr_volume vol = describe_volume(n, 3.0, DRR_VOXEL_I16_HU, voxels.data());
        std::vector<float> image(64 * 48);
        drr_view views[3];
        drr_pose pose{2.0, -1.0, 5.0, 3.0, 0.0, -4.0};
        drr_pose bad_pose = pose;
        bad_pose.rx_deg = std::numeric_limits<double>::quiet_NaN();

        const long calls = heap_calls_during([&] {
            CHECK(drr_set_volume(ctx, &vol, origin_point()) == DRR_OK);
            for (int v = 0; v < 3; ++v) {
                CHECK(drr_view_from_gantry(800.0, 1200.0, 60.0 * v, 64, 48, 2.5, &views[v]) == DRR_OK);
                CHECK(drr_set_view(ctx, v, &views[v]) == DRR_OK);
            }
            for (int repeat = 0; repeat < 3; ++repeat)
                for (int v = 0; v < 3; ++v) {
                    CHECK(drr_render(ctx, v, DRR_METHOD_SIDDON, &pose, image.data(), image.size()) == DRR_OK);
                    CHECK(drr_render(ctx, v, DRR_METHOD_TRILINEAR, &pose, image.data(), image.size()) == DRR_OK);
                }
            CHECK(drr_render(ctx, 0, DRR_METHOD_SIDDON, &bad_pose, image.data(), image.size()) ==
                  DRR_ERR_NOT_FINITE);
            CHECK(drr_render(ctx, 0, DRR_METHOD_SIDDON, &pose, image.data(), 3) == DRR_ERR_MEMORY);
            CHECK(drr_set_view(ctx, 5, &views[0]) == DRR_ERR_CAPACITY);
            (void)drr_status_string(DRR_ERR_RANGE);
            (void)drr_context_size(&cfg);
        });
        CHECK_MESSAGE(calls == 0, threads, " threads: ", calls, " heap calls after init");
        std::free(memory);
    }
}
