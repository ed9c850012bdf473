#include "common/register_setup.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "common/session.hpp"

namespace drr::tools {

drr_register_params scene_register_params(const Scene &scene, int32_t measure, int32_t method, int views,
                                          int max_evaluations) {
    drr_register_params p;
    std::memset(&p, 0, sizeof p);
    p.struct_size = sizeof p;
    p.measure = measure;
    p.method = method;
    p.views = views;
    p.optimizer = default_optimizer;
    p.levels = default_register_levels;
    p.firmness = measure != DRR_MEASURE_MUTUAL_INFORMATION && max_evaluations > DRR_FIRMNESS_EVALUATIONS;
    p.search = scene.search;
    for (int k = 0; k < 6; ++k) {
        p.initial_step[k] = k < 3 ? 2.0 : 4.0;
        p.final_step[k] = k < 3 ? 0.05 : 0.1;
    }
    p.max_evaluations = max_evaluations;
    return p;
}

drr_config register_config(const Scene &scene, int32_t method, uint64_t slab_bytes) {
    Scene registering = scene;
    registering.features = feature_of_method(method) | DRR_FEATURE_REGISTRATION;
    drr_config config = scene_config(registering, slab_bytes);
    config.histogram_bins = register_histogram_bins;
    return config;
}

double steady_seconds(void *) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int32_t measure_from_name(const std::string &name) {
    if (name == "ncc") return DRR_MEASURE_NCC;
    if (name == "gc") return DRR_MEASURE_GRADIENT_CORRELATION;
    if (name == "mi") return DRR_MEASURE_MUTUAL_INFORMATION;
    throw std::invalid_argument("unknown measure '" + name + "' (ncc, gc or mi)");
}

const char *measure_name(int32_t measure) {
    return measure == DRR_MEASURE_NCC ? "ncc" : measure == DRR_MEASURE_GRADIENT_CORRELATION ? "gc" : "mi";
}

int32_t optimizer_from_name(const std::string &name) {
    if (name == "best-neighbour") return DRR_OPTIMIZER_BEST_NEIGHBOUR;
    if (name == "nelder-mead") return DRR_OPTIMIZER_NELDER_MEAD;
    throw std::invalid_argument("unknown optimizer '" + name + "' (best-neighbour or nelder-mead)");
}

const char *optimizer_name(int32_t optimizer) {
    return optimizer == DRR_OPTIMIZER_NELDER_MEAD ? "nelder-mead" : "best-neighbour";
}

const char *outcome_name(int32_t outcome) {
    switch (outcome) {
        case DRR_REGISTER_CONVERGED: return "converged";
        case DRR_REGISTER_EVALUATION_BUDGET: return "evaluation budget reached";
        case DRR_REGISTER_TIME_BUDGET: return "time budget reached";
        case DRR_REGISTER_AT_BOUND: return "stopped at a search-space bound";
        case DRR_REGISTER_DEGENERATE: return "degenerate input";
        default: return "unknown outcome";
    }
}

std::vector<float> line_integrals_from_intensity(const std::vector<float> &intensity) {
    std::vector<float> out(intensity.size());
    for (std::size_t i = 0; i < intensity.size(); ++i) out[i] = float(-std::log(std::max(double(intensity[i]), 1e-6)));
    return out;
}

}  // namespace drr::tools
