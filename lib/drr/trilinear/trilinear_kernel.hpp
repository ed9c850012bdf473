// SPDX-License-Identifier: Apache-2.0
// The packet kernel of trilinear_packet.cpp, included once per instruction set: by
// trilinear_packet.cpp for the target the library is built for, and by trilinear_packet_avx2.cpp for
// AVX2, chosen at run time (both give the same bits). Define DRR_TRILINEAR_KERNEL (the namespace
// of this copy) before including it, and DRR_TRILINEAR_WIDE for 8 lanes of AVX2.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <utility>

#include "drr/common/calibration.hpp"
#include "drr/trilinear/trilinear.hpp"
#include "drr/trilinear/trilinear_packet.hpp"
#include "drr/trilinear/trilinear_ray.hpp"

// x86 intrinsics where they help; the portable vector code otherwise (or with
// DRR_PORTABLE_VECTORS defined, to test it), with the same results bit for bit.
#if (defined(__AVX2__) || defined(DRR_TRILINEAR_WIDE)) && !defined(DRR_PORTABLE_VECTORS)
#define DRR_TRILINEAR_AVX2 1
#include <immintrin.h>
#elif defined(__SSE2__) && !defined(DRR_PORTABLE_VECTORS)
#define DRR_TRILINEAR_SSE2 1
#include <emmintrin.h>
#endif

#define DRR_INLINE inline __attribute__((always_inline))

// No floating-point contraction (the project builds with -ffp-contract=off, CMakeLists.txt): a
// fused multiply-add would round differently from the multiply and add written here, and images
// of an FMA target (aarch64, x86-64-v3) would then differ from a baseline build's in the last bits.

namespace drr {
namespace {
namespace DRR_TRILINEAR_KERNEL {

using namespace trilinear_detail;

// Rays integrated together: one vector register of floats (SSE2, NEON: 4; AVX2: 8).
#if defined(__AVX2__) || defined(DRR_TRILINEAR_WIDE)
constexpr int lanes = 8;
#else
constexpr int lanes = 4;
#endif

typedef float vf __attribute__((vector_size(4 * lanes)));
typedef std::int32_t vi __attribute__((vector_size(4 * lanes)));
typedef std::uint32_t vu __attribute__((vector_size(4 * lanes)));
typedef std::int16_t vs __attribute__((vector_size(4 * lanes)));
typedef double vd __attribute__((vector_size(8 * lanes)));
typedef double hd __attribute__((vector_size(4 * lanes)));  // half the lanes, in double

using lane_indices = std::make_index_sequence<lanes>;
using half_lane_indices = std::make_index_sequence<lanes / 2>;

// Samples are summed in float over blocks of this many sample indices, the blocks in double.
constexpr int block_samples = 8;

// Lane constants of one packet. Sample indices j count from the packet's first sample.
struct Packet {
    vf c[3];  // voxel coordinates of each lane's sample `first`
    vf d[3];  // voxel coordinates per sample
    vi first, last, from, to;
    vf w_first, w_last;        // weights of samples first and last, in steps
    int end;                   // the packet integrates samples 0..end
    int fast_begin, fast_end;  // samples every lane takes whole, inside the outermost voxel centres
    int block_phase;           // (sample index of j = 0) mod block_samples
};

// Where each lane reads: the offset of its stencil's lower corner, and the weights of the upper
// neighbours along x, y, z.
struct Stencil {
    alignas(4 * lanes) std::uint32_t offset[lanes];
    vf wx, wy, wz;
};

// Lower stencil index and upper weight along one axis. Clamped: the field is constant between the
// outermost voxel centres and the faces. Unclamped, for c known to lie in [0, n - 1): the same
// index and weight without the clamps.
template <bool Clamp>
DRR_INLINE void stencil_axis(const vf &c, float top, float last_cell, vi &index, vf &lower, vf &weight) {
    vf cc = c;
    vf below = c;
    if (Clamp) {
        cc = cc > 0.0f ? cc : 0.0f;
        cc = cc < top ? cc : top;
        below = cc < last_cell ? cc : last_cell;
    }
    index = __builtin_convertvector(below, vi);
    lower = __builtin_convertvector(index, vf);
    weight = cc - lower;
}

template <bool Clamp, bool FloatOffsets>
DRR_INLINE void stencil_at(const GridConstants &g, const Packet &p, const vf &m, Stencil &s) {
    const vf x = p.c[0] + m * p.d[0];
    const vf y = p.c[1] + m * p.d[1];
    const vf z = p.c[2] + m * p.d[2];
    vi ix, iy, iz;
    vf fx, fy, fz;
    stencil_axis<Clamp>(x, g.top[0], g.last_cell[0], ix, fx, s.wx);
    stencil_axis<Clamp>(y, g.top[1], g.last_cell[1], iy, fy, s.wy);
    stencil_axis<Clamp>(z, g.top[2], g.last_cell[2], iz, fz, s.wz);
    // All terms are integers: exact in float while the grid holds at most 2^24 voxels, else the
    // z term is added in 32-bit integers.
    vu offset;
    if (FloatOffsets)
        offset = (vu)__builtin_convertvector(fx + fy * g.stride_y + fz * g.stride_z, vi);
    else
        offset = (vu)__builtin_convertvector(fx + fy * g.stride_y, vi) + (vu)iz * g.stride_z_int;
    // Through memory: a vector store and one scalar load per lane beat extracting every lane.
    std::memcpy(s.offset, &offset, sizeof offset);
    asm("" : "+m"(s.offset));
}

DRR_INLINE vf lerp(const vf &a, const vf &b, const vf &w) { return a + w * (b - a); }

inline std::uint32_t load_pair(const std::int16_t *p) {
    std::uint32_t v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// The voxel pairs (p[0], p[1]) at base + offset[l], one 32-bit word per lane.
template <std::size_t... L>
DRR_INLINE vu gather_pairs(const std::int16_t *base, const std::uint32_t *offset, std::index_sequence<L...>) {
    return vu{load_pair(base + offset[L])...};
}

template <std::size_t... L>
DRR_INLINE vf gather(const float *base, const std::uint32_t *offset, std::index_sequence<L...>) {
    return vf{base[offset[L]]...};
}

// Of the voxel pairs that gather_pairs() read: max(HU, -1000) of the lower voxel, and upper minus
// lower (both as max(HU, -1000)). Integer arithmetic, exact; the vector units' pairwise
// multiply-add where there is one.
DRR_INLINE void pair_terms(const vu &pairs, vf &lower, vf &difference) {
#if defined(DRR_TRILINEAR_AVX2)
    const __m256i t = _mm256_max_epi16((__m256i)pairs, _mm256_set1_epi16(-1000));
    lower = (vf)_mm256_cvtepi32_ps(_mm256_madd_epi16(t, _mm256_set1_epi32(0x00000001)));
    difference = (vf)_mm256_cvtepi32_ps(_mm256_madd_epi16(t, _mm256_set1_epi32(0x0001FFFF)));
#elif defined(DRR_TRILINEAR_SSE2)
    const __m128i t = _mm_max_epi16((__m128i)pairs, _mm_set1_epi16(-1000));
    lower = (vf)_mm_cvtepi32_ps(_mm_madd_epi16(t, _mm_set1_epi32(0x00000001)));
    difference = (vf)_mm_cvtepi32_ps(_mm_madd_epi16(t, _mm_set1_epi32(0x0001FFFF)));
#else
    vs hu = (vs)pairs;
    hu = hu < std::int16_t(-1000) ? vs{} + std::int16_t(-1000) : hu;
    const vi both = (vi)hu;
    const vi low_half = (vi)((vu)both << 16) >> 16;  // arithmetic shifts: sign-extended halves
    const vi high_half = both >> 16;
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
    lower = __builtin_convertvector(high_half, vf);
    difference = __builtin_convertvector(low_half - high_half, vf);
#else
    lower = __builtin_convertvector(low_half, vf);
    difference = __builtin_convertvector(high_half - low_half, vf);
#endif
#endif
}

// Trilinear kernel value of every lane (lerps along x, then y, then z). For int16 HU: the field of
// max(HU, -1000), plus 1000; all-air stencils give exactly 0.
DRR_INLINE vf value_at(const std::int16_t *voxels, const GridConstants &g, const Stencil &s) {
    const std::int16_t *p10 = voxels + g.up_y;
    const std::int16_t *p01 = voxels + g.up_z;
    const std::int16_t *p11 = p10 + g.up_z;
    vf lower, difference;
    pair_terms(gather_pairs(voxels, s.offset, lane_indices{}), lower, difference);
    const vf x00 = lower + s.wx * difference;
    pair_terms(gather_pairs(p10, s.offset, lane_indices{}), lower, difference);
    const vf x10 = lower + s.wx * difference;
    pair_terms(gather_pairs(p01, s.offset, lane_indices{}), lower, difference);
    const vf x01 = lower + s.wx * difference;
    pair_terms(gather_pairs(p11, s.offset, lane_indices{}), lower, difference);
    const vf x11 = lower + s.wx * difference;
    return lerp(lerp(x00, x10, s.wy), lerp(x01, x11, s.wy), s.wz) + 1000.0f;
}

DRR_INLINE vf value_at(const float *voxels, const GridConstants &g, const Stencil &s) {
    const float *p10 = voxels + g.up_y;
    const float *p01 = voxels + g.up_z;
    const float *p11 = p10 + g.up_z;
    const vf x00 = lerp(gather(voxels, s.offset, lane_indices{}), gather(voxels + 1, s.offset, lane_indices{}), s.wx);
    const vf x10 = lerp(gather(p10, s.offset, lane_indices{}), gather(p10 + 1, s.offset, lane_indices{}), s.wx);
    const vf x01 = lerp(gather(p01, s.offset, lane_indices{}), gather(p01 + 1, s.offset, lane_indices{}), s.wx);
    const vf x11 = lerp(gather(p11, s.offset, lane_indices{}), gather(p11 + 1, s.offset, lane_indices{}), s.wx);
    return lerp(lerp(x00, x10, s.wy), lerp(x01, x11, s.wy), s.wz);
}

// The curve's mu of the voxels at base + offset[l] (their HU through the table).
template <std::size_t... L>
DRR_INLINE vf gather_mu(const CalibratedHu *base, const float *mu_of_hu, const std::uint32_t *offset,
                        std::index_sequence<L...>) {
    return vf{mu_of_hu[int(base[offset[L]].hu) + calibration_table_offset]...};
}

// Through a calibration curve: each corner's mu from the table, then the float voxels' lerps, so
// that a calibrated CT gives the bits of the float CT holding the table's mu.
DRR_INLINE vf value_at(const CalibratedHu *voxels, const GridConstants &g, const Stencil &s) {
    const CalibratedHu *p10 = voxels + g.up_y;
    const CalibratedHu *p01 = voxels + g.up_z;
    const CalibratedHu *p11 = p10 + g.up_z;
    const float *t = g.mu_of_hu;
    const vf x00 =
        lerp(gather_mu(voxels, t, s.offset, lane_indices{}), gather_mu(voxels + 1, t, s.offset, lane_indices{}), s.wx);
    const vf x10 =
        lerp(gather_mu(p10, t, s.offset, lane_indices{}), gather_mu(p10 + 1, t, s.offset, lane_indices{}), s.wx);
    const vf x01 =
        lerp(gather_mu(p01, t, s.offset, lane_indices{}), gather_mu(p01 + 1, t, s.offset, lane_indices{}), s.wx);
    const vf x11 =
        lerp(gather_mu(p11, t, s.offset, lane_indices{}), gather_mu(p11 + 1, t, s.offset, lane_indices{}), s.wx);
    return lerp(lerp(x00, x10, s.wy), lerp(x01, x11, s.wy), s.wz);
}

// Per lane: the sum (in steps) of the closed blocks in double, of the open one in float. A block
// holds the samples whose index from the source is in [b * block_samples, (b + 1) * block_samples):
// fixed by the ray alone, so a lane's sum does not depend on its packet-mates or on the clip box.
struct Sums {
    hd low, high;
    vf block;
};

template <std::size_t... L>
DRR_INLINE void close_block(Sums &s, std::index_sequence<L...>) {
    const vd t = __builtin_convertvector(s.block, vd);
    s.low += __builtin_shufflevector(t, t, L...);
    s.high += __builtin_shufflevector(t, t, (L + lanes / 2)...);
    s.block = vf{};
}

DRR_INLINE void add_sample(const Packet &p, int j, const vf &v, Sums &s) {
    s.block += v;
    if (((j + p.block_phase) & (block_samples - 1)) == block_samples - 1) close_block(s, half_lane_indices{});
}

// Samples j0..j1, each lane weighing its own: 0 outside from..to, partial at first and last, 1
// else; positions clamped, so that every address is valid.
template <bool FloatOffsets, typename Voxel>
void add_masked(const Voxel *voxels, const GridConstants &g, const Packet &p, int j0, int j1, Sums &sums) {
    Sums s = sums;
    vf m = __builtin_convertvector(j0 - p.first, vf);  // sample index from each lane's first
    for (int j = j0; j <= j1; ++j) {
        Stencil st;
        stencil_at<true, FloatOffsets>(g, p, m, st);
        vf w = j == p.first ? p.w_first : (j == p.last ? p.w_last : vf{} + 1.0f);
        w = ((j >= p.from) & (j <= p.to)) ? w : vf{};
        add_sample(p, j, w * value_at(voxels, g, st), s);
        m += 1.0f;
    }
    sums = s;
}

// Samples j0..j1 that every lane takes whole, inside the outermost voxel centres: no weights, no
// clamps, the same values as add_masked() would give. Stencils are computed two samples ahead,
// off the path from one sample's loads to the next; three of them rotate, unrolled.
template <bool FloatOffsets, typename Voxel>
void add_fast(const Voxel *voxels, const GridConstants &g, const Packet &p, int j0, int j1, Sums &sums) {
    Sums s = sums;
    const vf m0 = __builtin_convertvector(j0 - p.first, vf);  // sample index from each lane's first
    vf m = m0;
    Stencil a, b, c;
    stencil_at<false, FloatOffsets>(g, p, m, a);
    if (j0 < j1) stencil_at<false, FloatOffsets>(g, p, m + 1.0f, b);
    int j = j0;
    // Only stencils of samples j0..j1 are computed: their positions need no clamp.
    for (; j + 4 <= j1; j += 3) {
        stencil_at<false, FloatOffsets>(g, p, m + 2.0f, c);
        add_sample(p, j, value_at(voxels, g, a), s);
        stencil_at<false, FloatOffsets>(g, p, m + 3.0f, a);
        add_sample(p, j + 1, value_at(voxels, g, b), s);
        stencil_at<false, FloatOffsets>(g, p, m + 4.0f, b);
        add_sample(p, j + 2, value_at(voxels, g, c), s);
        m += 3.0f;
    }
    // At most four samples left, the first two stencils ready.
    add_sample(p, j, value_at(voxels, g, a), s);
    if (j + 1 <= j1) add_sample(p, j + 1, value_at(voxels, g, b), s);
    for (int k = j + 2; k <= j1; ++k) {
        stencil_at<false, FloatOffsets>(g, p, m0 + float(k - j0), c);
        add_sample(p, k, value_at(voxels, g, c), s);
    }
    sums = s;
}

template <bool FloatOffsets, typename Voxel>
void integrate_packet(const Voxel *voxels, const GridConstants &g, const Packet &p, double *sum) {
    Sums s;
    s.low = hd{};
    s.high = hd{};
    s.block = vf{};
    if (p.fast_begin > p.fast_end) {
        add_masked<FloatOffsets>(voxels, g, p, 0, p.end, s);
    } else {
        add_masked<FloatOffsets>(voxels, g, p, 0, p.fast_begin - 1, s);
        add_fast<FloatOffsets>(voxels, g, p, p.fast_begin, p.fast_end, s);
        add_masked<FloatOffsets>(voxels, g, p, p.fast_end + 1, p.end, s);
    }
    close_block(s, half_lane_indices{});
    std::memcpy(sum, &s.low, sizeof s.low);
    std::memcpy(sum + lanes / 2, &s.high, sizeof s.high);
}

// Ray planning runs on half a packet at a time, in double vectors of native width. Every
// operation is the one the scalar planning of trilinear_ray.hpp does, lane by lane, so the
// packet takes the reference's samples and weights bit for bit.
constexpr int half_lanes = lanes / 2;
typedef std::int64_t hm __attribute__((vector_size(4 * lanes)));  // lane masks of hd
typedef std::int32_t hi __attribute__((vector_size(2 * lanes)));
typedef float hf __attribute__((vector_size(2 * lanes)));

using trilinear_detail::max_of;
using trilinear_detail::min_of;
DRR_INLINE hd min_of(const hd &a, const hd &b) { return b < a ? b : a; }
DRR_INLINE hd max_of(const hd &a, const hd &b) { return a < b ? b : a; }
using trilinear_detail::ceil_of;
using trilinear_detail::floor_of;
using trilinear_detail::clip_to_box;

// Rays longer than this many steps are left to the scalar kernel: below, every sample index
// converts through 32-bit integers exactly.
constexpr double max_ray_steps = 536870912.0;  // 2^29

// floor_of() and ceil_of() for |x| < 2^30.
DRR_INLINE hd floor_of(const hd &x) {
    const hd t = __builtin_convertvector(__builtin_convertvector(x, hi), hd);
    return t > x ? t - 1.0 : t;
}
DRR_INLINE hd ceil_of(const hd &x) {
    const hd t = __builtin_convertvector(__builtin_convertvector(x, hi), hd);
    return t < x ? t + 1.0 : t;
}

// clip_to_box() of half a packet whose rays run parallel to no axis.
DRR_INLINE void clip_to_box(const BoxFaces &box, const hd inverse_u[3], const hd &length, hd &begin, hd &end) {
    begin = hd{};
    end = length;
    for (int a = 0; a < 3; ++a) {
        const hd t_low = box.low[a] * inverse_u[a];
        const hd t_high = box.high[a] * inverse_u[a];
        begin = max_of(begin, min_of(t_low, t_high));
        end = min_of(end, max_of(t_low, t_high));
    }
}

// The lanes of one packet, one array element per lane. Sample indices are from the source.
struct LanePlans {
    double first[lanes], last[lanes], from[lanes], to[lanes];
    double fast_first[lanes], fast_last[lanes];  // samples taken whole and unclamped, if any
    float w_first[lanes], w_last[lanes];         // weights of samples first and last, in steps
    float c[3][lanes];                           // voxel coordinates of sample `first`
    float d[3][lanes];                           // voxel coordinates per sample
    bool active[lanes];
};

// Samples at least unclamped_margin inside the outermost voxel centres, taken whole: first..last,
// none when first > last. The rounding here is far below the margin.
void fast_samples(const SourcePlan &source, const Ray &ray, const RaySamples &s, double *first, double *last) {
    *first = max_of(s.from, s.first + 1.0);
    *last = min_of(s.to, s.last - 1.0);
    if (!source.any_unclamped) {
        *last = *first - 1.0;
        return;
    }
    Interval inner{0.0, ray.length};
    for (int a = 0; a < 3; ++a) {
        if (!source.bounds[a]) continue;
        if (ray.u[a] == 0.0) {
            if (!(source.unclamped.low[a] <= 0.0 && source.unclamped.high[a] > 0.0)) inner = Interval{0.0, 0.0};
            continue;
        }
        const double t_low = source.unclamped.low[a] * ray.inverse_u[a];
        const double t_high = source.unclamped.high[a] * ray.inverse_u[a];
        inner.begin = max_of(inner.begin, min_of(t_low, t_high));
        inner.end = min_of(inner.end, max_of(t_low, t_high));
    }
    if (inner.empty()) {
        *last = *first - 1.0;
        return;
    }
    *first = max_of(*first, ceil_of(inner.begin * source.per_mm - 0.5));
    *last = min_of(*last, floor_of(inner.end * source.per_mm - 0.5));
}

// Plans lane l, one ray at a time, with the scalar reference's functions.
void plan_lane(const SourcePlan &source, const double target[3], int l, LanePlans *out) {
    const double step = source.step;
    out->active[l] = false;
    Ray ray;
    if (!make_ray(source.mm, target, &ray) || !(ray.length < max_ray_steps * step)) return;
    RaySamples s;
    if (!plan_samples(source.faces, source.per_mm, ray, &s)) return;
    out->active[l] = true;
    out->first[l] = s.first;
    out->last[l] = s.last;
    out->from[l] = s.from;
    out->to[l] = s.to;
    out->w_first[l] = float(sample_weight(s, step, s.first) * source.per_mm);
    out->w_last[l] = float(sample_weight(s, step, s.last) * source.per_mm);
    fast_samples(source, ray, s, &out->fast_first[l], &out->fast_last[l]);
    const double t_first = (s.first + 0.5) * step;
    for (int a = 0; a < 3; ++a) {
        const double dc = ray.u[a] / source.spacing[a];
        out->c[a][l] = float(source.voxels[a] + t_first * dc);
        out->d[a][l] = float(step * dc);
    }
}

// Plans lanes l0 .. l0 + half_lanes - 1 at once: the operations of plan_lane(), lane by lane, for
// rays of non-zero length parallel to no axis; others go to plan_lane().
void plan_half(const SourcePlan &source, const double (*targets)[3], int l0, LanePlans *out) {
    const double step = source.step;
    const double per_mm = source.per_mm;
    hd d[3];
    for (int a = 0; a < 3; ++a)
        for (int i = 0; i < half_lanes; ++i) d[a][i] = targets[i][a] - source.mm[a];
    const hd length_squared = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    hd length;
    for (int i = 0; i < half_lanes; ++i) length[i] = std::sqrt(length_squared[i]);
    // Divisions only by non-zero numbers, so that no lane raises a floating-point exception.
    hm usual = (length > 0.0) & (length < max_ray_steps * step);
    const hd inverse_length = 1.0 / (usual ? length : hd{} + 1.0);
    hd u[3], inverse_u[3];
    for (int a = 0; a < 3; ++a) {
        u[a] = d[a] * inverse_length;
        usual &= u[a] != 0.0;
    }
    bool all_usual = true;
    for (int i = 0; i < half_lanes; ++i) all_usual = all_usual && usual[i] != 0;
    if (!all_usual) {
        for (int i = 0; i < half_lanes; ++i) plan_lane(source, targets[i], l0 + i, out);
        return;
    }
    for (int a = 0; a < 3; ++a) inverse_u[a] = length / d[a];
    hd in_begin, in_end, tissue_begin, tissue_end;
    clip_to_box(source.faces.volume, inverse_u, length, in_begin, in_end);
    clip_to_box(source.faces.tissue, inverse_u, length, tissue_begin, tissue_end);
    hm hit = (in_begin < in_end) & (tissue_begin < tissue_end);
    // Lanes that miss compute on zeros, so that every conversion below is in range.
    in_begin = hit ? in_begin : hd{};
    in_end = hit ? in_end : hd{};
    tissue_begin = hit ? tissue_begin : hd{};
    tissue_end = hit ? tissue_end : hd{};
    const hd first = floor_of(in_begin * per_mm);
    const hd last = ceil_of(in_end * per_mm) - 1.0;
    const hd from = max_of(first, floor_of(tissue_begin * per_mm));
    const hd to = min_of(last, ceil_of(tissue_end * per_mm) - 1.0);
    hit &= from <= to;
    const hd w_first = (min_of((first + 1.0) * step, in_end) - max_of(first * step, in_begin)) * per_mm;
    const hd w_last = (min_of((last + 1.0) * step, in_end) - max_of(last * step, in_begin)) * per_mm;

    hd fast_first = max_of(from, first + 1.0);
    hd fast_last = min_of(to, last - 1.0);
    if (!source.any_unclamped) {
        fast_last = fast_first - 1.0;
    } else if (source.any_bound) {
        hd inner_begin = hd{}, inner_end = length;
        for (int a = 0; a < 3; ++a) {
            if (!source.bounds[a]) continue;
            const hd t_low = source.unclamped.low[a] * inverse_u[a];
            const hd t_high = source.unclamped.high[a] * inverse_u[a];
            inner_begin = max_of(inner_begin, min_of(t_low, t_high));
            inner_end = min_of(inner_end, max_of(t_low, t_high));
        }
        const hm inner = hit & (inner_begin < inner_end);
        inner_begin = inner ? inner_begin : hd{};
        inner_end = inner ? inner_end : hd{};
        fast_first = max_of(fast_first, ceil_of(inner_begin * per_mm - 0.5));
        fast_last = inner ? min_of(fast_last, floor_of(inner_end * per_mm - 0.5)) : fast_first - 1.0;
    }

    const hd t_first = (first + 0.5) * step;
    for (int a = 0; a < 3; ++a) {
        const hd dc = u[a] / source.spacing[a];
        const hf c = __builtin_convertvector(source.voxels[a] + t_first * dc, hf);
        const hf per_sample = __builtin_convertvector(step * dc, hf);
        for (int i = 0; i < half_lanes; ++i) {
            out->c[a][l0 + i] = c[i];
            out->d[a][l0 + i] = per_sample[i];
        }
    }
    const hf wf = __builtin_convertvector(w_first, hf);
    const hf wl = __builtin_convertvector(w_last, hf);
    for (int i = 0; i < half_lanes; ++i) {
        const int l = l0 + i;
        out->first[l] = first[i];
        out->last[l] = last[i];
        out->from[l] = from[i];
        out->to[l] = to[i];
        out->fast_first[l] = fast_first[i];
        out->fast_last[l] = fast_last[i];
        out->w_first[l] = wf[i];
        out->w_last[l] = wl[i];
        out->active[l] = hit[i] != 0;
    }
}

// Copies lane `from` of the plans to lane `to`.
void copy_lane(LanePlans *p, int from, int to) {
    p->first[to] = p->first[from];
    p->last[to] = p->last[from];
    p->from[to] = p->from[from];
    p->to[to] = p->to[from];
    p->fast_first[to] = p->fast_first[from];
    p->fast_last[to] = p->fast_last[from];
    p->w_first[to] = p->w_first[from];
    p->w_last[to] = p->w_last[from];
    for (int a = 0; a < 3; ++a) {
        p->c[a][to] = p->c[a][from];
        p->d[a][to] = p->d[a][from];
    }
}

// Integrals of up to `lanes` rays; rays that integrate nothing give exactly 0.
template <typename Voxel>
void integrate_lanes(const TrilinearFan &fan, const double (*targets)[3], int count, double *integrals) {
    const VoxelGrid &grid = *fan.grid;
    const GridConstants &g = fan.constants;
    const SourcePlan &source = fan.source;
    const double step = source.step;
    // Lanes beyond `count` plan the last ray again.
    double padded[lanes][3];
    for (int l = 0; l < lanes; ++l)
        for (int a = 0; a < 3; ++a) padded[l][a] = targets[l < count ? l : count - 1][a];
    LanePlans plans;
    for (int l0 = 0; l0 < lanes; l0 += half_lanes) plan_half(source, padded + l0, l0, &plans);
    int any = -1;
    for (int l = 0; l < count; ++l) {
        integrals[l] = 0.0;
        if (plans.active[l]) {
            any = l;
        } else {
            // Rays of more than max_ray_steps steps: the scalar kernel (the same samples).
            Ray ray;
            if (make_ray(source.mm, targets[l], &ray) && !(ray.length < max_ray_steps * step))
                integrals[l] = trilinear_line_integral(grid, fan.clip, step, source.mm, targets[l]);
        }
    }
    if (any < 0) return;
    // Lanes without a ray of their own repeat an active one; their results are dropped.
    for (int l = 0; l < lanes; ++l)
        if (l >= count || !plans.active[l]) copy_lane(&plans, any, l);

    double base = plans.from[0];
    for (int l = 1; l < lanes; ++l) base = min_of(base, plans.from[l]);
    Packet p;
    std::memcpy(&p.c, plans.c, sizeof p.c);
    std::memcpy(&p.d, plans.d, sizeof p.d);
    std::memcpy(&p.w_first, plans.w_first, sizeof p.w_first);
    std::memcpy(&p.w_last, plans.w_last, sizeof p.w_last);
    std::int32_t first[lanes], last[lanes], from[lanes], to[lanes];
    double end = 0.0, fast_begin = 0.0, fast_end = 1e300;
    for (int l = 0; l < lanes; ++l) {
        first[l] = std::int32_t(plans.first[l] - base);
        last[l] = std::int32_t(plans.last[l] - base);
        from[l] = std::int32_t(plans.from[l] - base);
        to[l] = std::int32_t(plans.to[l] - base);
        end = max_of(end, plans.to[l] - base);
        fast_begin = max_of(fast_begin, plans.fast_first[l] - base);
        fast_end = min_of(fast_end, plans.fast_last[l] - base);
    }
    std::memcpy(&p.first, first, sizeof p.first);
    std::memcpy(&p.last, last, sizeof p.last);
    std::memcpy(&p.from, from, sizeof p.from);
    std::memcpy(&p.to, to, sizeof p.to);
    p.end = int(end);
    p.fast_begin = int(fast_begin);
    p.fast_end = int(min_of(fast_end, end));
    p.block_phase = int(base - double(block_samples) * floor_of(base / double(block_samples)));
    double sum[lanes];
    const auto *voxels = static_cast<const Voxel *>(grid.voxels);
    if (g.float_offsets)
        integrate_packet<true>(voxels, g, p, sum);
    else
        integrate_packet<false>(voxels, g, p, sum);
    for (int l = 0; l < count; ++l)
        if (plans.active[l]) integrals[l] = sum[l] * step * grid.mu_per_value;
}

// Integrals of up to trilinear_packet_rays rays, `lanes` at a time.
void integrate(const TrilinearFan &fan, const double (*targets)[3], int count, double *integrals) {
    for (int r = 0; r < count; r += lanes) {
        const int n = count - r < lanes ? count - r : lanes;
        if (fan.constants.mu_of_hu != nullptr)
            integrate_lanes<CalibratedHu>(fan, targets + r, n, integrals + r);
        else if (fan.grid->voxel_type == VoxelType::i16_hu)
            integrate_lanes<std::int16_t>(fan, targets + r, n, integrals + r);
        else
            integrate_lanes<float>(fan, targets + r, n, integrals + r);
    }
}

}  // namespace DRR_TRILINEAR_KERNEL
}  // namespace
}  // namespace drr

#undef DRR_INLINE
#undef DRR_TRILINEAR_AVX2
#undef DRR_TRILINEAR_SSE2
