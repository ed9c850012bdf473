// SPDX-License-Identifier: Apache-2.0
// drr-lf-lab (issue 18 experiments, not for the library): light-field interpolation variants
// prototyped on the host. Slab slices are rendered lazily with drr_slab_render_slice (exact
// Siddon whole-line integrals, the library's own) on a fine image-plane lattice (--fine mm)
// anchored like the library's, so that any coarser regular lattice (a multiple of it) or a
// non-uniform one (a subset) is read from the same samples; only the slices the poses touch are
// built. Each variant renders the poses' DRRs in scalar double code and is compared with the
// Siddon DRR and with a supersampled trilinear reference. It re-derives the pose and ray
// geometry in a few lines of its own on purpose: the variants change how rays map to samples,
// which the library's kernel does not expose. docs/benchmarks.md ("Ideas tried") gives the
// figures and the commands, e.g. in a work directory:
//   python3 host_tools/lab/make_blocks.py            # blocks.mhd + blocks.raw, 256^3 at 2 mm
//   cp host_tools/lab/*.json .
//   build/host_tools/drr-lf-lab --scene blocks-ap.json --poses 16 --variant "base:" --variant "ls:fit=ls"
//       --variant "combo:warp=1;zstar=auto;fit=ls"     (one command line)
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>
#include <sstream>

#include <CLI/CLI.hpp>

#include "common/image_error.hpp"
#include "common/median.hpp"
#include "common/parse.hpp"
#include "common/scene.hpp"
#include "common/session.hpp"
#include "common/slab_accuracy.hpp"
#include "common/slab_build.hpp"
#include "common/tool_main.hpp"

namespace {

using namespace drr::tools;
using Clock = std::chrono::steady_clock;

struct V3 {
    double x = 0, y = 0, z = 0;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator*(double k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 v3(const double *p) { return {p[0], p[1], p[2]}; }

struct M3 {
    double m[3][3];
    V3 operator*(V3 a) const {
        return {m[0][0] * a.x + m[0][1] * a.y + m[0][2] * a.z, m[1][0] * a.x + m[1][1] * a.y + m[1][2] * a.z,
                m[2][0] * a.x + m[2][1] * a.y + m[2][2] * a.z};
    }
};
M3 mul(const M3 &a, const M3 &b) {
    M3 c{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
            for (int k = 0; k < 3; ++k) c.m[i][j] += a.m[i][k] * b.m[k][j];
    return c;
}
M3 transpose(const M3 &a) {
    M3 c{};
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) c.m[i][j] = a.m[j][i];
    return c;
}
// R = Rz * Ry * Rx (degrees), as rotation_from_pose().
M3 rotation(const drr_pose &p) {
    const double d = M_PI / 180.0;
    const double cx = std::cos(p.rx_deg * d), sx = std::sin(p.rx_deg * d);
    const double cy = std::cos(p.ry_deg * d), sy = std::sin(p.ry_deg * d);
    const double cz = std::cos(p.rz_deg * d), sz = std::sin(p.rz_deg * d);
    const M3 rx{{{1, 0, 0}, {0, cx, -sx}, {0, sx, cx}}};
    const M3 ry{{{cy, 0, sy}, {0, 1, 0}, {-sy, 0, cy}}};
    const M3 rz{{{cz, -sz, 0}, {sz, cz, 0}, {0, 0, 1}}};
    return mul(rz, mul(ry, rx));
}

struct Fan {
    V3 source, first, col, row;
    int cols = 0, rows = 0;
    V3 pixel(double a, double b) const { return first + a * col + b * row; }
};
Fan fan_in_ct(const drr_view &view, const drr_pose &pose, V3 iso) {
    const M3 to_ct = transpose(rotation(pose));
    const V3 t{pose.tx_mm, pose.ty_mm, pose.tz_mm};
    const V3 u = view.pixel_mm[0] * v3(view.detector_u), v = view.pixel_mm[1] * v3(view.detector_v);
    const V3 first = v3(view.detector_center_mm) - (0.5 * (view.cols - 1)) * u - (0.5 * (view.rows - 1)) * v;
    Fan f;
    f.source = to_ct * (v3(view.source_mm) - t) + iso;
    f.first = to_ct * (first - t) + iso;
    f.col = to_ct * u;
    f.row = to_ct * v;
    f.cols = view.cols;
    f.rows = view.rows;
    return f;
}

// The planes: focal through the identity source, image at depth `image_depth` from it.
struct Planes {
    V3 n, au, av, focal_origin, image_origin;
    double image_depth = 0;  // n . (image_origin - focal_origin)
};
Planes planes_of(const drr_view &view, V3 iso, double image_offset_mm) {
    Planes p;
    p.au = v3(view.detector_u);
    p.av = v3(view.detector_v);
    p.n = cross(p.au, p.av);
    const double len = std::sqrt(dot(p.n, p.n));
    p.n = (1.0 / len) * p.n;
    if (dot(p.n, v3(view.detector_center_mm) - v3(view.source_mm)) < 0) p.n = -1.0 * p.n;
    p.focal_origin = v3(view.source_mm) + iso;
    p.image_origin = iso + image_offset_mm * p.n;
    p.image_depth = dot(p.n, p.image_origin - p.focal_origin);
    return p;
}
struct Ray4 {
    double u, v, s, t;
};
Ray4 ray_of(const Planes &p, V3 from, V3 to) {
    const V3 d = to - from;
    const double along = dot(p.n, d);
    const V3 f = from + (dot(p.n, p.focal_origin - from) / along) * d;
    const V3 i = from + (dot(p.n, p.image_origin - from) / along) * d;
    return {dot(p.au, f - p.focal_origin), dot(p.av, f - p.focal_origin), dot(p.au, i - p.image_origin),
            dot(p.av, i - p.image_origin)};
}

struct Range {
    double lo = HUGE_VAL, hi = -HUGE_VAL;
    void add(double x) {
        lo = std::min(lo, x);
        hi = std::max(hi, x);
    }
};

// The bounds of the search space's rays (the planner's 9^3 x 8 poses, 4 corner rays each).
struct Extents {
    Range u, v, s, t;
    double anchor_s = 0, anchor_t = 0;
};
Extents extents_of(const Planes &p, const drr_view &view, const drr_search_space &search, V3 iso) {
    Extents e;
    const Fan rest = fan_in_ct(view, drr_pose{0, 0, 0, 0, 0, 0}, iso);
    const Ray4 anchor = ray_of(p, rest.source, rest.pixel(0, 0));
    e.anchor_s = anchor.s;
    e.anchor_t = anchor.t;
    const auto angle = [&](int axis, int k) {
        return search.lo[axis] + (search.hi[axis] - search.lo[axis]) * double(k) / 8.0;
    };
    for (int kx = 0; kx < 9; ++kx)
        for (int ky = 0; ky < 9; ++ky)
            for (int kz = 0; kz < 9; ++kz)
                for (int shift = 0; shift < 8; ++shift) {
                    const drr_pose pose{angle(0, kx), angle(1, ky), angle(2, kz),
                                        (shift & 1) ? search.hi[3] : search.lo[3],
                                        (shift & 2) ? search.hi[4] : search.lo[4],
                                        (shift & 4) ? search.hi[5] : search.lo[5]};
                    const Fan f = fan_in_ct(view, pose, iso);
                    for (int c = 0; c < 4; ++c) {
                        const Ray4 r = ray_of(p, f.source, f.pixel((c & 1) ? view.cols - 1 : 0, (c & 2) ? view.rows - 1 : 0));
                        e.u.add(r.u);
                        e.v.add(r.v);
                        e.s.add(r.s);
                        e.t.add(r.t);
                    }
                }
    return e;
}

// Samples of a whole (regular) axis covering `r` plus `margin` samples either side.
struct Axis {
    double first = 0, step = 1;
    int count = 0;
};
Axis covering(const Range &r, double reference, double step, int margin) {
    const double k_lo = std::floor((r.lo - reference) / step) - margin;
    const double k_hi = std::ceil((r.hi - reference) / step) + margin;
    return Axis{reference + k_lo * step, step, int(k_hi - k_lo + 1)};
}

// Fine slices of one plane placement, rendered on demand.
class SliceCache {
public:
    SliceCache(Session &session, const drr_slab_info &planned, const Planes &p, const Extents &e, double fine_mm)
        : session_(session), info_(planned), planes_(p) {
        s_ = covering(Range{e.s.lo - 6.0, e.s.hi + 6.0}, e.anchor_s, fine_mm, 0);
        t_ = covering(Range{e.t.lo - 6.0, e.t.hi + 6.0}, e.anchor_t, fine_mm, 0);
        const double o[3] = {p.image_origin.x, p.image_origin.y, p.image_origin.z};
        for (int k = 0; k < 3; ++k) info_.image_origin_mm[k] = o[k];
        info_.s = drr_slab_axis{s_.first, s_.step, int32_t(s_.count)};
        info_.t = drr_slab_axis{t_.first, t_.step, t_.count};
        info_.u.step_mm = info_.v.step_mm = 1.0;
        info_.u.count = info_.v.count = 2;
        info_.value_type = DRR_SLAB_F32;
        info_.scale = 1.0;
        info_.payload_bytes = 4ull * s_.count * t_.count * 4ull;
    }
    const Axis &s() const { return s_; }
    const Axis &t() const { return t_; }
    const Planes &planes() const { return planes_; }
    // The slice of focal point (u, v) mm.
    const float *slice(double u, double v) {
        const auto key = std::make_pair(std::llround(u * 1000.0), std::llround(v * 1000.0));
        auto it = cache_.find(key);
        if (it != cache_.end()) return it->second.data();
        drr_slab_info info = info_;
        info.u.first_mm = u;
        info.v.first_mm = v;
        std::vector<float> samples(std::size_t(s_.count) * std::size_t(t_.count));
        const auto start = Clock::now();
        check(drr_slab_render_slice(session_.context(), &info, 0, 0, samples.data(), samples.size()),
              "drr_slab_render_slice");
        build_s_ += std::chrono::duration<double>(Clock::now() - start).count();
        return cache_.emplace(key, std::move(samples)).first->second.data();
    }
    std::size_t slices() const { return cache_.size(); }
    double build_s() const { return build_s_; }

private:
    Session &session_;
    drr_slab_info info_;
    Planes planes_;
    Axis s_, t_;
    std::map<std::pair<long long, long long>, std::vector<float>> cache_;
    double build_s_ = 0;
};

// A coarse image-plane axis: positions (fine indices) of its samples, regular or not.
struct Lattice {
    std::vector<double> pos;  // fine units, increasing
    bool regular = true;
    double first = 0, step = 1;  // regular: pos[k] = first + k * step
    // Cell k with pos[k] <= g < pos[k+1] (clamped so that k-1 .. k+2 exist when cubic).
    int cell(double g, int lo_margin, int hi_margin) const {
        int k;
        if (regular)
            k = int(std::floor((g - first) / step));
        else
            k = int(std::upper_bound(pos.begin(), pos.end(), g) - pos.begin()) - 1;
        return std::clamp(k, lo_margin, int(pos.size()) - 2 - hi_margin);
    }
};

// Regular coarse lattice of spacing `step_mm` anchored at the fine lattice's anchor sample
// (fine index of the anchor: (anchor - first) / fine), covering [lo, hi] plus 2 samples.
Lattice regular_lattice(const Axis &fine, double anchor, const Range &r, double step_mm) {
    const double ratio = std::round(step_mm / fine.step);
    const double anchor_f = std::round((anchor - fine.first) / fine.step);
    const double lo_f = (r.lo - fine.first) / fine.step, hi_f = (r.hi - fine.first) / fine.step;
    const double k_lo = std::floor((lo_f - anchor_f) / ratio) - 2, k_hi = std::ceil((hi_f - anchor_f) / ratio) + 2;
    Lattice l;
    l.regular = true;
    l.first = anchor_f + k_lo * ratio;
    l.step = ratio;
    for (double k = k_lo; k <= k_hi; ++k) l.pos.push_back(anchor_f + k * ratio);
    if (l.pos.front() < 0 || l.pos.back() > fine.count - 1) throw std::runtime_error("lattice outside fine slices");
    return l;
}

enum class Kernel { linear, catmull_rom, catmull_rom_s, cubic_bspline_approx };

struct Variant {
    std::string name;
    double offset_mm = 0;       // image plane at isocentre + offset * n
    double focal_u = 10, focal_v = 10;
    double image_s = 0.75, image_t = 0.75;
    double zstar_mm = NAN;      // depth correction: depth (offset from isocentre) where neighbours' rays meet; NaN: none
    Kernel kernel = Kernel::linear;
    double warp = 0;            // > 0: non-uniform (s, t) lattice, strength
    int warp_window = 8;        // fine samples of smoothing of the density
    int uvavg = 0;              // 1: each focal sample the hat-weighted average of 3 x 3 sub-slices at half the focal step
    int fit = 0;                // 0: point samples; 1: least-squares fit of the (s, t) hats to the fine slice; 2: hat-weighted average
};

// Coefficients on lattice positions `pos` (fine indices) of the hats that fit the fine samples
// y[0], y[stride], ... best in least squares (mode 1) or their hat-weighted averages (mode 2).
void fit_axis(const std::vector<double> &pos, const float *y, std::size_t stride, int mode, double *out) {
    const int m = int(pos.size());
    std::vector<double> diag(std::size_t(m), 0.0), off(std::size_t(m), 0.0), rhs(std::size_t(m), 0.0);
    for (int k = 0; k + 1 < m; ++k) {
        const int a = int(pos[std::size_t(k)]), b = int(pos[std::size_t(k) + 1]);
        const double len = b - a;
        for (int j = a; j <= b; ++j) {
            const double w1 = (j - a) / len, w0 = 1.0 - w1;
            const double share = (j == a || j == b) ? 0.5 : 1.0;  // a lattice point is shared by two cells
            const double f = y[std::size_t(j) * stride];
            diag[std::size_t(k)] += share * w0 * w0;
            diag[std::size_t(k) + 1] += share * w1 * w1;
            off[std::size_t(k)] += share * w0 * w1;
            rhs[std::size_t(k)] += share * w0 * f;
            rhs[std::size_t(k) + 1] += share * w1 * f;
        }
    }
    if (mode == 2) {
        for (int k = 0; k < m; ++k) {
            const double mass = diag[std::size_t(k)] + (k > 0 ? off[std::size_t(k) - 1] : 0.0) + off[std::size_t(k)];
            out[k] = rhs[std::size_t(k)] / mass;
        }
        return;
    }
    // Thomas algorithm on the tridiagonal Gram matrix.
    std::vector<double> c(std::size_t(m), 0.0), d(std::size_t(m), 0.0);
    for (int k = 0; k < m; ++k) {
        const double lower = k > 0 ? off[std::size_t(k) - 1] : 0.0;
        const double denom = diag[std::size_t(k)] - (k > 0 ? lower * c[std::size_t(k) - 1] : 0.0);
        c[std::size_t(k)] = off[std::size_t(k)] / denom;
        d[std::size_t(k)] = (rhs[std::size_t(k)] - (k > 0 ? lower * d[std::size_t(k) - 1] : 0.0)) / denom;
    }
    for (int k = m - 1; k >= 0; --k) out[k] = d[std::size_t(k)] - (k + 1 < m ? c[std::size_t(k)] * out[k + 1] : 0.0);
}

// A fine-sized copy of `slice` whose entries at the lattice points hold the fitted coefficients
// (clamped at 0: slab samples are >= 0).
std::vector<float> fitted_slice(const float *slice, int ns, int nt, const std::vector<double> &ps, const std::vector<double> &pt,
                                int mode) {
    const std::size_t ms = ps.size(), mt = pt.size();
    std::vector<float> along_s(std::size_t(nt) * ms);
    std::vector<double> out(std::max(ms, mt));
    for (int it = 0; it < nt; ++it) {
        fit_axis(ps, slice + std::size_t(it) * std::size_t(ns), 1, mode, out.data());
        for (std::size_t k = 0; k < ms; ++k) along_s[std::size_t(it) * ms + k] = float(out[k]);
    }
    std::vector<float> result(std::size_t(ns) * std::size_t(nt), 0.0f);
    for (std::size_t k = 0; k < ms; ++k) {
        fit_axis(pt, along_s.data() + k, ms, mode, out.data());
        for (std::size_t j = 0; j < mt; ++j)
            result[std::size_t(pt[j]) * std::size_t(ns) + std::size_t(ps[k])] = float(std::max(0.0, out[j]));
    }
    return result;
}

struct Result {
    std::vector<std::vector<float>> images;
    double bytes_u16 = 0;
    int reads = 16;
    double kernel_s = 0;
    int samples_s = 0, samples_t = 0, samples_u = 0, samples_v = 0;
};

inline void weights_cr(double x, double w[4]) {
    const double x2 = x * x, x3 = x2 * x;
    w[0] = -0.5 * x3 + x2 - 0.5 * x;
    w[1] = 1.5 * x3 - 2.5 * x2 + 1.0;
    w[2] = -1.5 * x3 + 2.0 * x2 + 0.5 * x;
    w[3] = 0.5 * x3 - 0.5 * x2;
}

struct Lab {
    Session &session;
    const drr_slab_info &planned;
    const drr_view &view;
    const drr_search_space &search;
    V3 iso;
    double fine_mm;
    std::map<long long, std::unique_ptr<SliceCache>> caches;
    std::map<long long, Extents> extents;

    SliceCache &cache(double offset_mm) {
        const long long key = std::llround(offset_mm * 1000);
        auto it = caches.find(key);
        if (it != caches.end()) return *it->second;
        const Planes p = planes_of(view, iso, offset_mm);
        const Extents e = extents_of(p, view, search, iso);
        extents[key] = e;
        return *caches.emplace(key, std::make_unique<SliceCache>(session, planned, p, e, fine_mm)).first->second;
    }

    // Non-uniform lattice: samples placed with density 1 + warp * normalised gradient energy of
    // the identity-pose slab slice through the source (the central slice), along each axis,
    // averaged over the other axis; as many samples as the regular lattice of the same spacing.
    Lattice warped_lattice(SliceCache &c, bool along_s, const Range &r, double anchor, double step_mm, double warp,
                           int window) {
        const Lattice reg = regular_lattice(along_s ? c.s() : c.t(), anchor, r, step_mm);
        const float *slice = c.slice(0.0, 0.0);
        const int ns = c.s().count, nt = c.t().count;
        const int n = along_s ? ns : nt;
        std::vector<double> energy(std::size_t(n), 0.0);
        for (int it = 0; it < nt; ++it)
            for (int is = 1; is + 1 < ns; ++is) {
                if (along_s) {
                    const double d2 = double(slice[it * ns + is + 1]) - 2.0 * slice[it * ns + is] + slice[it * ns + is - 1];
                    energy[std::size_t(is)] += std::abs(d2);
                }
            }
        if (!along_s)
            for (int it = 1; it + 1 < nt; ++it)
                for (int is = 0; is < ns; ++is) {
                    const double d2 = double(slice[(it + 1) * ns + is]) - 2.0 * slice[it * ns + is] + slice[(it - 1) * ns + is];
                    energy[std::size_t(it)] += std::abs(d2);
                }
        // Smooth (box of `window` fine samples), normalise to mean 1 over the lattice's span.
        std::vector<double> density(std::size_t(n), 0.0);
        for (int k = 0; k < n; ++k) {
            double sum = 0;
            int m = 0;
            for (int j = std::max(0, k - window); j <= std::min(n - 1, k + window); ++j, ++m) sum += energy[std::size_t(j)];
            density[std::size_t(k)] = sum / m;
        }
        const int f0 = int(reg.pos.front()), f1 = int(reg.pos.back());
        double mean = 0;
        for (int k = f0; k <= f1; ++k) mean += density[std::size_t(k)];
        mean /= (f1 - f0 + 1);
        std::vector<double> cdf(std::size_t(n) + 1, 0.0);
        for (int k = f0; k <= f1; ++k) cdf[std::size_t(k) + 1] = cdf[std::size_t(k)] + 1.0 + warp * density[std::size_t(k)] / mean;
        // Same number of samples as the regular lattice, from f0 to f1, at fine positions (distinct).
        const int count = int(reg.pos.size());
        const double total = cdf[std::size_t(f1)] - cdf[std::size_t(f0)];
        Lattice l;
        l.regular = false;
        int k = f0;
        for (int j = 0; j < count; ++j) {
            const double target = cdf[std::size_t(f0)] + total * j / (count - 1);
            while (k < f1 && cdf[std::size_t(k) + 1] - 0.5 * (cdf[std::size_t(k) + 1] - cdf[std::size_t(k)]) < target) ++k;
            double p = k;
            if (!l.pos.empty() && p <= l.pos.back()) p = l.pos.back() + 1;
            l.pos.push_back(p);
        }
        if (l.pos.back() > n - 1) throw std::runtime_error("warped lattice outside");
        return l;
    }

    Result render(const Variant &var, const std::vector<drr_pose> &poses) {
        SliceCache &c = cache(var.offset_mm);
        const Extents &e = extents[std::llround(var.offset_mm * 1000)];
        const Planes &p = c.planes();
        Lattice ls, lt;
        if (var.warp > 0) {
            ls = warped_lattice(c, true, e.s, e.anchor_s, var.image_s, var.warp, var.warp_window);
            lt = warped_lattice(c, false, e.t, e.anchor_t, var.image_t, var.warp, var.warp_window);
        } else {
            ls = regular_lattice(c.s(), e.anchor_s, e.s, var.image_s);
            lt = regular_lattice(c.t(), e.anchor_t, e.t, var.image_t);
        }
        const Axis au = covering(e.u, 0.0, var.focal_u, 1), av = covering(e.v, 0.0, var.focal_v, 1);
        Result res;
        // Bytes of the slab the planner would make (its extents: one sample of margin).
        const double ns_slab = std::ceil((e.s.hi - e.s.lo) / var.image_s) + 3, nt_slab = std::ceil((e.t.hi - e.t.lo) / var.image_t) + 3;
        res.samples_s = int(ns_slab);
        res.samples_t = int(nt_slab);
        res.samples_u = au.count;
        res.samples_v = av.count;
        res.bytes_u16 = 2.0 * ns_slab * nt_slab * au.count * av.count;
        const bool cubic_s = var.kernel != Kernel::linear, cubic_t = var.kernel == Kernel::catmull_rom;
        res.reads = 4 * (cubic_s ? 4 : 2) * (cubic_t ? 4 : 2);
        const double D = p.image_depth;
        const double Z = std::isnan(var.zstar_mm) ? D : D + (var.zstar_mm - var.offset_mm);
        const int fs = c.s().count;
        std::map<std::pair<long long, long long>, std::vector<float>> fitted, averaged;
        for (const drr_pose &pose : poses) {
            const Fan f = fan_in_ct(view, pose, iso);
            // The slices this image needs, fetched before the timed loop.
            int iu_lo = 1 << 30, iu_hi = -(1 << 30), iv_lo = 1 << 30, iv_hi = -(1 << 30);
            for (int cnr = 0; cnr < 4; ++cnr) {
                const Ray4 r = ray_of(p, f.source, f.pixel((cnr & 1) ? f.cols - 1 : 0, (cnr & 2) ? f.rows - 1 : 0));
                const int iu = int(std::floor((r.u - au.first) / au.step)), iv = int(std::floor((r.v - av.first) / av.step));
                iu_lo = std::min(iu_lo, iu);
                iu_hi = std::max(iu_hi, iu + 1);
                iv_lo = std::min(iv_lo, iv);
                iv_hi = std::max(iv_hi, iv + 1);
            }
            const int nu = iu_hi - iu_lo + 1, nv = iv_hi - iv_lo + 1;
            std::vector<const float *> slices(std::size_t(nu * nv));
            for (int a = 0; a < nu; ++a)
                for (int b = 0; b < nv; ++b)
                {
                    const double fu = au.first + (iu_lo + a) * au.step, fv = av.first + (iv_lo + b) * av.step;
                    const float *raw = c.slice(fu, fv);
                    if (var.uvavg != 0) {
                        const auto key = std::make_pair(std::llround(fu * 1000), std::llround(fv * 1000));
                        auto it = averaged.find(key);
                        if (it == averaged.end()) {
                            std::vector<float> sum(std::size_t(c.s().count) * std::size_t(c.t().count), 0.0f);
                            const double w[3] = {0.25, 0.5, 0.25};
                            for (int i = -1; i <= 1; ++i)
                                for (int j = -1; j <= 1; ++j) {
                                    const float *sub = c.slice(fu + 0.5 * i * au.step, fv + 0.5 * j * av.step);
                                    const float ww = float(w[i + 1] * w[j + 1]);
                                    for (std::size_t q = 0; q < sum.size(); ++q) sum[q] += ww * sub[q];
                                }
                            it = averaged.emplace(key, std::move(sum)).first;
                        }
                        raw = it->second.data();
                    }
                    if (var.fit != 0) {
                        const auto key = std::make_pair(std::llround(fu * 1000), std::llround(fv * 1000));
                        auto it = fitted.find(key);
                        if (it == fitted.end())
                            it = fitted.emplace(key, fitted_slice(raw, c.s().count, c.t().count, ls.pos, lt.pos, var.fit)).first;
                        raw = it->second.data();
                    }
                    slices[std::size_t(a * nv + b)] = raw;
                }
            std::vector<float> image(std::size_t(f.cols) * std::size_t(f.rows));
            const auto start = Clock::now();
            for (int b = 0; b < f.rows; ++b)
                for (int a = 0; a < f.cols; ++a) {
                    const Ray4 r = ray_of(p, f.source, f.pixel(a, b));
                    const double gu = (r.u - au.first) / au.step, gv = (r.v - av.first) / av.step;
                    const int iu = std::clamp(int(std::floor(gu)), iu_lo, iu_hi - 1);
                    const int iv = std::clamp(int(std::floor(gv)), iv_lo, iv_hi - 1);
                    const double wu = gu - iu, wv = gv - iv;
                    double value = 0;
                    for (int corner = 0; corner < 4; ++corner) {
                        const int ku = iu + (corner >> 1), kv = iv + (corner & 1);
                        const double w_uv = ((corner >> 1) ? wu : 1 - wu) * ((corner & 1) ? wv : 1 - wv);
                        double s = r.s, t = r.t;
                        if (Z != D) {
                            // Where the neighbour's ray through the current ray's point at depth Z meets the image plane.
                            const double fu = au.first + ku * au.step, fv = av.first + kv * av.step;
                            const double pu = r.u + (r.s - r.u) * Z / D, pv = r.v + (r.t - r.v) * Z / D;
                            s = fu + (pu - fu) * D / Z;
                            t = fv + (pv - fv) * D / Z;
                        }
                        const float *slice = slices[std::size_t((ku - iu_lo) * nv + (kv - iv_lo))];
                        // Fine-lattice coordinates, then the coarse cell.
                        const double gs = (s - c.s().first) / c.s().step, gt = (t - c.t().first) / c.t().step;
                        const int cs = ls.cell(gs, cubic_s ? 1 : 0, cubic_s ? 1 : 0);
                        const int ct = lt.cell(gt, cubic_t ? 1 : 0, cubic_t ? 1 : 0);
                        double ws[4], wt[4];
                        int os[4], ot[4], ms, mt;
                        if (cubic_s) {
                            weights_cr(std::clamp((gs - ls.pos[std::size_t(cs)]) / (ls.pos[std::size_t(cs) + 1] - ls.pos[std::size_t(cs)]), 0.0, 1.0), ws);
                            for (int k = 0; k < 4; ++k) os[k] = int(ls.pos[std::size_t(cs - 1 + k)]);
                            ms = 4;
                        } else {
                            const double x = std::clamp((gs - ls.pos[std::size_t(cs)]) / (ls.pos[std::size_t(cs) + 1] - ls.pos[std::size_t(cs)]), 0.0, 1.0);
                            ws[0] = 1 - x;
                            ws[1] = x;
                            os[0] = int(ls.pos[std::size_t(cs)]);
                            os[1] = int(ls.pos[std::size_t(cs) + 1]);
                            ms = 2;
                        }
                        if (cubic_t) {
                            weights_cr(std::clamp((gt - lt.pos[std::size_t(ct)]) / (lt.pos[std::size_t(ct) + 1] - lt.pos[std::size_t(ct)]), 0.0, 1.0), wt);
                            for (int k = 0; k < 4; ++k) ot[k] = int(lt.pos[std::size_t(ct - 1 + k)]);
                            mt = 4;
                        } else {
                            const double x = std::clamp((gt - lt.pos[std::size_t(ct)]) / (lt.pos[std::size_t(ct) + 1] - lt.pos[std::size_t(ct)]), 0.0, 1.0);
                            wt[0] = 1 - x;
                            wt[1] = x;
                            ot[0] = int(lt.pos[std::size_t(ct)]);
                            ot[1] = int(lt.pos[std::size_t(ct) + 1]);
                            mt = 2;
                        }
                        double acc = 0;
                        for (int j = 0; j < mt; ++j) {
                            double rowv = 0;
                            const float *line = slice + std::size_t(ot[j]) * std::size_t(fs);
                            for (int i = 0; i < ms; ++i) rowv += ws[i] * line[os[i]];
                            acc += wt[j] * rowv;
                        }
                        value += w_uv * acc;
                    }
                    image[std::size_t(b) * std::size_t(f.cols) + std::size_t(a)] = float(value);
                }
            res.kernel_s += std::chrono::duration<double>(Clock::now() - start).count();
            res.images.push_back(std::move(image));
        }
        res.kernel_s /= double(poses.size());
        return res;
    }
};

// Edge-weighted mean depth (offset from the isocentre along the beam) of the CT inside the
// identity pose's beam: weight = |grad HU perpendicular to the beam|, the edges seen edge-on.
double auto_zstar(const drr_volume &vol, const drr_view &view, V3 iso) {
    if (vol.voxel_type != DRR_VOXEL_I16_HU) return 0.0;
    const Planes p = planes_of(view, iso, 0.0);
    const auto *hu = static_cast<const std::int16_t *>(vol.voxels);
    const int nx = vol.dims[0], ny = vol.dims[1], nz = vol.dims[2];
    const double half_s = 0.5 * view.cols * view.pixel_mm[0] * p.image_depth / std::sqrt(dot(v3(view.detector_center_mm) - v3(view.source_mm), v3(view.detector_center_mm) - v3(view.source_mm)));
    const double half_t = 0.5 * view.rows * view.pixel_mm[1] * half_s / (0.5 * view.cols * view.pixel_mm[0]);
    double sw = 0, swz = 0;
    const auto at = [&](int i, int j, int k) { return double(hu[(std::size_t(k) * ny + j) * nx + i]); };
    for (int k = 1; k + 1 < nz; ++k)
        for (int j = 1; j + 1 < ny; ++j)
            for (int i = 1; i + 1 < nx; ++i) {
                const V3 g{(at(i + 1, j, k) - at(i - 1, j, k)) / (2 * vol.spacing_mm[0]), (at(i, j + 1, k) - at(i, j - 1, k)) / (2 * vol.spacing_mm[1]),
                           (at(i, j, k + 1) - at(i, j, k - 1)) / (2 * vol.spacing_mm[2])};
                const double g2 = dot(g, g);
                if (g2 == 0) continue;
                const V3 x{vol.origin_mm[0] + i * vol.spacing_mm[0], vol.origin_mm[1] + j * vol.spacing_mm[1], vol.origin_mm[2] + k * vol.spacing_mm[2]};
                const V3 q = x - p.focal_origin;
                const double z = dot(p.n, q);
                const double ss = dot(p.au, q) * p.image_depth / z, tt = dot(p.av, q) * p.image_depth / z;
                if (std::abs(ss) > half_s || std::abs(tt) > half_t) continue;
                const double gn = dot(g, p.n);
                const double w = std::sqrt(std::max(0.0, g2 - gn * gn));
                sw += w;
                swz += w * (z - p.image_depth);
            }
    return sw > 0 ? swz / sw : 0.0;
}

struct Err {
    double median = 0, worst = 0;
};
Err psnr(const std::vector<std::vector<float>> &images, const std::vector<std::vector<float>> &reference) {
    std::vector<double> v;
    for (std::size_t p = 0; p < images.size(); ++p) v.push_back(image_error(images[p], reference[p]).psnr_db);
    return {median(v), *std::min_element(v.begin(), v.end())};
}

double g_auto_zstar = 0.0;

// "name:key=value;key=value" variants, e.g. "base:" or "dz60:offset=-60" or "cr:kernel=cr".
Variant parse_variant(const std::string &text) {
    Variant v;
    const std::size_t colon = text.find(':');
    v.name = text.substr(0, colon);
    if (colon == std::string::npos) return v;
    std::stringstream items(text.substr(colon + 1));
    std::string item;
    while (std::getline(items, item, ';')) {
        if (item.empty()) continue;
        const std::size_t eq = item.find('=');
        const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
        if (key == "offset") v.offset_mm = std::stod(value);
        else if (key == "focal") v.focal_u = v.focal_v = std::stod(value);
        else if (key == "fu") v.focal_u = std::stod(value);
        else if (key == "fv") v.focal_v = std::stod(value);
        else if (key == "image") v.image_s = v.image_t = std::stod(value);
        else if (key == "is") v.image_s = std::stod(value);
        else if (key == "it") v.image_t = std::stod(value);
        else if (key == "zstar") v.zstar_mm = value == "auto" ? g_auto_zstar : std::stod(value);
        else if (key == "kernel") v.kernel = value == "cr" ? Kernel::catmull_rom : value == "crs" ? Kernel::catmull_rom_s : Kernel::linear;
        else if (key == "warp") v.warp = std::stod(value);
        else if (key == "window") v.warp_window = std::stoi(value);
        else if (key == "uvavg") v.uvavg = std::stoi(value);
        else if (key == "fit") v.fit = value == "ls" ? 1 : value == "avg" ? 2 : 0;
        else throw std::invalid_argument("variant key " + key);
    }
    return v;
}

struct Options {
    std::string scene;
    std::vector<std::string> variants;
    int poses = 16;
    unsigned seed = 1;
    double fine = 0.25;
    double ref_step = 0.5;
    int threads = 2;
    int dump_pose = 0;
    bool per_pose = false;
    std::string dump;  // prefix: PGM of pose 0 (Siddon, and each variant's |error|)
};

void write_pgm(const std::string &path, const std::vector<float> &img, int cols, int rows, double lo, double hi) {
    FILE *f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) throw std::runtime_error(path);
    std::fprintf(f, "P5\n%d %d\n255\n", cols, rows);
    for (float x : img) {
        const double g = std::clamp((x - lo) / (hi - lo), 0.0, 1.0);
        std::fputc(int(g * 255.0 + 0.5), f);
    }
    std::fclose(f);
}

int run(const Options &o) {
    const Scene scene = o.scene.empty() ? default_scene() : load_scene(o.scene);
    SlabBuilder builder(scene, o.threads);
    Scene rendering = scene;
    rendering.threads = o.threads;
    rendering.features = DRR_FEATURE_SIDDON | DRR_FEATURE_TRILINEAR | DRR_FEATURE_LIGHTFIELD;
    rendering.slab.loaded = false;
    rendering.trilinear_step_mm = o.ref_step;
    rendering.views.assign(1, scene.views[0]);
    Session session(scene_config(rendering, 0));
    session.set_volume(builder.ct.volume, builder.isocenter.data());
    session.set_view(0, rendering.views[0]);
    Scene plain = rendering;
    plain.trilinear_step_mm = 0;
    Session voxel_step(scene_config(plain, 0));
    voxel_step.set_volume(builder.ct.volume, builder.isocenter.data());
    voxel_step.set_view(0, rendering.views[0]);

    g_auto_zstar = auto_zstar(builder.ct.volume, scene.views[0], V3{builder.isocenter[0], builder.isocenter[1], builder.isocenter[2]});
    std::printf("auto z* (edge-weighted mean depth in the beam): %.1f mm\n", g_auto_zstar);
    const std::vector<drr_pose> poses = random_poses(scene.search, o.poses, o.seed);
    std::vector<std::vector<float>> siddon(poses.size()), ref(poses.size()), tri(poses.size());
    const auto start = Clock::now();
    for (std::size_t k = 0; k < poses.size(); ++k) {
        session.render(0, DRR_METHOD_SIDDON, poses[k], siddon[k]);
        session.render(0, DRR_METHOD_TRILINEAR, poses[k], ref[k]);
        voxel_step.render(0, DRR_METHOD_TRILINEAR, poses[k], tri[k]);
    }
    std::fprintf(stderr, "references: %.1f s\n", std::chrono::duration<double>(Clock::now() - start).count());
    const Err sid_ref = psnr(siddon, ref), tri_ref = psnr(tri, ref), tri_sid = psnr(tri, siddon);
    std::printf("# %s, %d poses seed %u, fine %g mm, reference trilinear step %g mm\n", builder.ct.description.c_str(),
                o.poses, o.seed, o.fine, o.ref_step);
    std::printf("| method | vs Siddon med, worst | vs ref med, worst |\n");
    std::printf("| siddon | - | %.1f, %.1f |\n", sid_ref.median, sid_ref.worst);
    std::printf("| trilinear voxel step | %.1f, %.1f | %.1f, %.1f |\n", tri_sid.median, tri_sid.worst, tri_ref.median,
                tri_ref.worst);
    std::fflush(stdout);

    drr_slab_info planned;
    check(drr_slab_plan(builder.session.context(), 0, &scene.search, 10.0, 0.75, DRR_SLAB_F32, &planned), "drr_slab_plan");
    const std::array<double, 3> &c = builder.isocenter;
    Lab lab{builder.session, planned, scene.views[0], scene.search, V3{c[0], c[1], c[2]}, o.fine, {}, {}};
    std::printf("| variant | focal u/v mm | image s/t mm | counts u,v,s,t | MiB u16 | reads/px | scalar kernel ms (1 thread) | vs "
                "Siddon med, worst | vs ref med, worst | slices built, s |\n|---|---|---|---|---:|---:|---:|---|---|---|\n");
    for (const std::string &text : o.variants) {
        const Variant v = parse_variant(text);
        const Result r = lab.render(v, poses);
        const Err es = psnr(r.images, siddon), er = psnr(r.images, ref);
        SliceCache &cache = lab.cache(v.offset_mm);
        const std::size_t dp = std::size_t(o.dump_pose);
        if (o.per_pose)
            for (std::size_t k = 0; k < poses.size(); ++k)
                std::printf("  pose %zu (%.2f %.2f %.2f %.1f %.1f %.1f): vs Siddon %.1f, vs ref %.1f; Siddon vs ref %.1f\n", k,
                            poses[k].rx_deg, poses[k].ry_deg, poses[k].rz_deg, poses[k].tx_mm, poses[k].ty_mm, poses[k].tz_mm,
                            image_error(r.images[k], siddon[k]).psnr_db, image_error(r.images[k], ref[k]).psnr_db,
                            image_error(siddon[k], ref[k]).psnr_db);
        if (!o.dump.empty()) {
            const drr_view &w = scene.views[0];
            if (&text == &o.variants.front()) {
                const auto mm = std::minmax_element(siddon[dp].begin(), siddon[dp].end());
                write_pgm(o.dump + "siddon.pgm", siddon[dp], w.cols, w.rows, *mm.first, *mm.second);
                std::vector<float> d(siddon[dp].size());
                for (std::size_t i = 0; i < d.size(); ++i) d[i] = std::abs(siddon[dp][i] - ref[dp][i]);
                write_pgm(o.dump + "siddon-ref-err.pgm", d, w.cols, w.rows, 0, 0.05 * (*mm.second - *mm.first));
            }
            const auto mm = std::minmax_element(siddon[dp].begin(), siddon[dp].end());
            std::vector<float> d(siddon[dp].size());
            for (std::size_t i = 0; i < d.size(); ++i) d[i] = std::abs(r.images[dp][i] - siddon[dp][i]);
            write_pgm(o.dump + v.name + "-err.pgm", d, w.cols, w.rows, 0, 0.05 * (*mm.second - *mm.first));
        }
        std::printf("| %s `%s` | %g/%g | %g/%g | %d,%d,%d,%d | %.0f | %d | %.1f | %.1f, %.1f | %.1f, %.1f | %zu, %.0f |\n",
                    v.name.c_str(), text.c_str(), v.focal_u, v.focal_v, v.image_s, v.image_t, r.samples_u, r.samples_v,
                    r.samples_s, r.samples_t, r.bytes_u16 / 1048576.0, r.reads, 1000 * r.kernel_s, es.median, es.worst,
                    er.median, er.worst, cache.slices(), cache.build_s());
        std::fflush(stdout);
    }
    return 0;
}

}  // namespace

int main(int argc, char **argv) {
    Options o;
    CLI::App app{"lf-lab: light-field interpolation experiments (issue 18)"};
    app.add_option("--scene", o.scene, "scene file");
    app.add_option("--variant", o.variants, "NAME:key=value;... (offset, focal, fu, fv, image, is, it, zstar, kernel=linear|cr|crs, warp, window)");
    app.add_option("--poses", o.poses);
    app.add_option("--seed", o.seed);
    app.add_option("--fine", o.fine, "fine image-plane lattice mm");
    app.add_option("--ref-step", o.ref_step, "trilinear reference step mm");
    app.add_option("--threads", o.threads);
    app.add_option("--dump", o.dump, "prefix of PGM dumps of pose --dump-pose");
    app.add_option("--dump-pose", o.dump_pose);
    app.add_flag("--per-pose", o.per_pose);
    return drr::tools::parse_and_run(app, argc, argv, "drr-lf-lab", [&] { return run(o); });
}
