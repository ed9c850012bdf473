// SPDX-License-Identifier: Apache-2.0
#include "common/slab_accuracy.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>

#include "common/image_error.hpp"
#include "common/median.hpp"

namespace drr::tools {
namespace {

// The body's outline: where the reference crosses this share of its largest value.
constexpr double body_share = 0.02;
// "Bone edge": a step of more than this share of the centre pose's range per pixel.
constexpr double steep_share = 0.02;
// The largest errors: this share of each pose's pixels.
constexpr double top_share = 0.01;

drr_pose pose_of(const double x[6]) { return drr_pose{x[0], x[1], x[2], x[3], x[4], x[5]}; }

double gradient(const std::vector<float> &r, int cols, int rows, int a, int b) {
    const auto at = [&](int x, int y) { return double(r[std::size_t(y) * std::size_t(cols) + std::size_t(x)]); };
    const int a0 = std::max(a - 1, 0), a1 = std::min(a + 1, cols - 1);
    const int b0 = std::max(b - 1, 0), b1 = std::min(b + 1, rows - 1);
    const double gx = a1 > a0 ? (at(a1, b) - at(a0, b)) / double(a1 - a0) : 0.0;
    const double gy = b1 > b0 ? (at(a, b1) - at(a, b0)) / double(b1 - b0) : 0.0;
    return std::sqrt(gx * gx + gy * gy);
}

}  // namespace

std::vector<drr_pose> random_poses(const drr_search_space &s, int count, unsigned seed) {
    std::mt19937_64 random(seed);
    std::vector<drr_pose> poses;
    for (int p = 0; p < count; ++p) {
        double x[6];
        for (int k = 0; k < 6; ++k) x[k] = std::uniform_real_distribution<double>(s.lo[k], s.hi[k])(random);
        poses.push_back(drr_pose{x[0], x[1], x[2], x[3], x[4], x[5]});
    }
    return poses;
}

std::vector<drr_pose> accuracy_poses(const drr_search_space &s, int count, unsigned seed) {
    if (count < 1) throw std::invalid_argument("accuracy poses: at least one");
    std::vector<drr_pose> poses;
    double mid[6];
    for (int k = 0; k < 6; ++k) mid[k] = 0.5 * (s.lo[k] + s.hi[k]);
    poses.push_back(pose_of(mid));
    for (int k = 0; k < 6; ++k)
        for (const double end : {s.lo[k], s.hi[k]}) {
            double x[6];
            std::copy(mid, mid + 6, x);
            x[k] = end;
            poses.push_back(pose_of(x));
        }
    if (count <= int(poses.size())) {
        poses.resize(std::size_t(count));
        return poses;
    }
    std::mt19937_64 random(seed);
    const int rest = count - int(poses.size());
    std::vector<int> corners(64);
    for (int c = 0; c < 64; ++c) corners[std::size_t(c)] = c;
    std::shuffle(corners.begin(), corners.end(), random);
    corners.resize(std::size_t(std::min(64, rest / 2)));
    for (const int c : corners) {
        double x[6];
        for (int k = 0; k < 6; ++k) x[k] = (c >> k) & 1 ? s.hi[k] : s.lo[k];
        poses.push_back(pose_of(x));
    }
    while (int(poses.size()) < count) {
        double x[6];
        for (int k = 0; k < 6; ++k) x[k] = std::uniform_real_distribution<double>(s.lo[k], s.hi[k])(random);
        poses.push_back(pose_of(x));
    }
    return poses;
}

std::vector<PixelClass> classify_pixels(const std::vector<float> &reference, int cols, int rows, double edge_threshold) {
    const float peak = *std::max_element(reference.begin(), reference.end());
    const auto body = [&](int a, int b) {
        return double(reference[std::size_t(b) * std::size_t(cols) + std::size_t(a)]) > body_share * double(peak);
    };
    std::vector<PixelClass> classes(reference.size(), elsewhere);
    for (int b = 0; b < rows; ++b)
        for (int a = 0; a < cols; ++a) {
            bool inside = false, outside = false;
            for (int y = std::max(b - 1, 0); y <= std::min(b + 1, rows - 1); ++y)
                for (int x = std::max(a - 1, 0); x <= std::min(a + 1, cols - 1); ++x) (body(x, y) ? inside : outside) = true;
            PixelClass &c = classes[std::size_t(b) * std::size_t(cols) + std::size_t(a)];
            if (peak > 0.0f && inside && outside)
                c = skin_edge;
            else if (gradient(reference, cols, rows, a, b) > edge_threshold)
                c = bone_edge;
        }
    return classes;
}

void add_error_places(const std::vector<float> &image, const std::vector<float> &reference, int cols, int rows,
                      double edge_threshold, ErrorPlaces *places) {
    const std::vector<PixelClass> classes = classify_pixels(reference, cols, rows, edge_threshold);
    std::vector<float> errors(image.size());
    for (std::size_t i = 0; i < image.size(); ++i) errors[i] = std::abs(image[i] - reference[i]);
    // The value the largest top_share of the errors reach; only errors above 0 count as large.
    std::vector<float> sorted = errors;
    const std::size_t keep = std::max<std::size_t>(1, std::size_t(top_share * double(errors.size())));
    std::nth_element(sorted.begin(), sorted.end() - std::ptrdiff_t(keep), sorted.end());
    const float large = std::max(sorted[sorted.size() - keep], std::nextafter(0.0f, 1.0f));
    for (std::size_t i = 0; i < errors.size(); ++i) {
        places->all[classes[i]] += 1.0;
        if (errors[i] >= large) places->top[classes[i]] += 1.0;
    }
}

drr_slab_accuracy measure_slab_accuracy(Session &session, int view, const std::vector<drr_pose> &poses, unsigned seed,
                                        int32_t reference) {
    if (poses.empty()) throw std::invalid_argument("measure_slab_accuracy: no poses");
    std::vector<std::vector<float>> light(poses.size()), exact(poses.size());
    for (std::size_t p = 0; p < poses.size(); ++p) {
        session.render(view, DRR_METHOD_LIGHTFIELD, poses[p], light[p]);
        session.render(view, reference, poses[p], exact[p]);
    }
    return accuracy_of_images(light, exact, session.view(view).cols, session.view(view).rows, seed, reference);
}

drr_slab_accuracy accuracy_of_images(const std::vector<std::vector<float>> &light,
                                     const std::vector<std::vector<float>> &exact, int cols, int rows, unsigned seed,
                                     int32_t reference) {
    if (light.empty() || light.size() != exact.size()) throw std::invalid_argument("accuracy: images do not pair up");
    drr_slab_accuracy a{};
    a.struct_size = sizeof a;
    a.poses = int32_t(light.size());
    a.seed = seed;
    a.reference_method = reference;
    std::vector<double> psnr, rmse;
    ErrorPlaces places;
    for (std::size_t p = 0; p < light.size(); ++p) {
        const ImageError e = image_error(light[p], exact[p]);
        psnr.push_back(e.psnr_db);
        rmse.push_back(e.rmse);
        a.max_abs_error = std::max(a.max_abs_error, e.max_abs);
        if (p == 0) a.edge_threshold = steep_share * e.range;
        add_error_places(light[p], exact[p], cols, rows, a.edge_threshold, &places);
    }
    a.psnr_median_db = median(psnr);
    a.psnr_worst_db = *std::min_element(psnr.begin(), psnr.end());
    a.rmse_median = median(rmse);
    a.rmse_worst = *std::max_element(rmse.begin(), rmse.end());
    const double all = places.all[0] + places.all[1] + places.all[2];
    const double top = places.top[0] + places.top[1] + places.top[2];
    a.area_bone_edge = places.all[bone_edge] / all;
    a.area_skin_edge = places.all[skin_edge] / all;
    a.area_elsewhere = places.all[elsewhere] / all;
    if (top > 0.0) {
        a.top_bone_edge = places.top[bone_edge] / top;
        a.top_skin_edge = places.top[skin_edge] / top;
        a.top_elsewhere = places.top[elsewhere] / top;
    }
    return a;
}

std::string describe_accuracy(const drr_slab_accuracy &a) {
    if (a.poses == 0) return "accuracy         not measured (drr-slab --measure FILE measures it)\n";
    char text[1024];
    std::snprintf(text, sizeof text,
                  "accuracy         %d poses (centre, faces, corners, random; seed %u), light field against %s:\n"
                  "                 PSNR median %.1f dB, worst %.1f dB; RMSE median %.3g, worst %.3g; largest error %.3g\n"
                  "                 largest 1%% of errors: %.0f%% on bone edges (steps above %.3g per pixel), %.0f%% on the "
                  "skin edge, %.0f%% elsewhere; of all pixels %.0f%%, %.0f%%, %.0f%%\n",
                  a.poses, a.seed, a.reference_method == DRR_METHOD_SIDDON ? "Siddon" : "trilinear", a.psnr_median_db,
                  a.psnr_worst_db, a.rmse_median, a.rmse_worst, a.max_abs_error, 100.0 * a.top_bone_edge,
                  a.edge_threshold, 100.0 * a.top_skin_edge, 100.0 * a.top_elsewhere, 100.0 * a.area_bone_edge,
                  100.0 * a.area_skin_edge, 100.0 * a.area_elsewhere);
    std::string out = text;
    if (a.fit_supersample >= 2) {
        std::snprintf(text, sizeof text, "samples          least-squares fitted to slices %d times finer\n",
                      a.fit_supersample);
        out += text;
    }
    if (a.target_psnr_db > 0.0) {
        std::snprintf(text, sizeof text, "target           median PSNR >= %.1f dB\n", a.target_psnr_db);
        out += text;
    }
    if (a.target_worst_psnr_db > 0.0) {
        std::snprintf(text, sizeof text, "target           worst PSNR >= %.1f dB\n", a.target_worst_psnr_db);
        out += text;
    }
    if (a.target_max_error > 0.0) {
        std::snprintf(text, sizeof text, "target           largest error <= %.3g\n", a.target_max_error);
        out += text;
    }
    return out;
}

}  // namespace drr::tools
