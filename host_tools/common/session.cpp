// SPDX-License-Identifier: Apache-2.0
#include "common/session.hpp"

#include <cstdlib>
#include <cstring>

#include "common/names.hpp"

namespace drr::tools {

void check(drr_status status, const std::string &call) {
    if (status != DRR_OK) throw DrrError(call, status);
}

void Session::FreeAligned::operator()(void *p) const { std::free(p); }

Session::Session(const drr_config &config) : config_(config) {
    bytes_ = drr_context_size(&config_);
    if (bytes_ == 0) {
        // An invalid configuration: init without memory checks it first and says why.
        drr_context *unused = nullptr;
        const drr_status why = drr_context_init(nullptr, 0, &config_, &unused);
        throw DrrError("drr_context_size", why != DRR_OK ? why : DRR_ERR_ARGUMENT);
    }
    const std::size_t rounded = (bytes_ + DRR_CONTEXT_ALIGNMENT - 1) / DRR_CONTEXT_ALIGNMENT * DRR_CONTEXT_ALIGNMENT;
    memory_.reset(std::aligned_alloc(DRR_CONTEXT_ALIGNMENT, rounded));
    if (!memory_) throw std::bad_alloc();
    check(drr_context_init(memory_.get(), bytes_, &config_, &context_), "drr_context_init");
    views_.resize(std::size_t(config_.max_views));
}

void Session::set_volume(const drr_volume &volume, const double isocenter_ct_mm[3]) {
    check(drr_set_volume(context_, &volume, isocenter_ct_mm), "drr_set_volume");
}

void Session::set_view(int index, const drr_view &view) {
    check(drr_set_view(context_, index, &view), "drr_set_view");
    views_.at(std::size_t(index)) = view;
}

void Session::set_view_output(int index, const drr_view_output &output) {
    check(drr_set_view_output(context_, index, &output), "drr_set_view_output");
}

void Session::render(int view, int32_t method, const drr_pose &pose, std::vector<float> &image) {
    const drr_view &v = views_.at(std::size_t(view));
    image.resize(std::size_t(v.cols) * std::size_t(v.rows));
    check(drr_render(context_, view, method, &pose, image.data(), image.size()), "drr_render");
}

drr_config make_config(int threads, int views, int cols, int rows, uint32_t features, double trilinear_step_mm) {
    drr_config config;
    std::memset(&config, 0, sizeof config);
    config.struct_size = sizeof config;
    config.threads = threads;
    config.max_views = views;
    config.max_cols = cols;
    config.max_rows = rows;
    config.features = features;
    config.trilinear_step_mm = trilinear_step_mm;
    return config;
}

namespace {

const Named<int32_t> methods[] = {
    {"siddon", DRR_METHOD_SIDDON}, {"trilinear", DRR_METHOD_TRILINEAR}, {"lightfield", DRR_METHOD_LIGHTFIELD}};

}  // namespace

int32_t method_from_name(const std::string &name) { return value_named(methods, name, "method"); }
const char *method_name(int32_t method) { return name_of(methods, method); }

uint32_t feature_of_method(int32_t method) {
    return method == DRR_METHOD_SIDDON      ? DRR_FEATURE_SIDDON
           : method == DRR_METHOD_TRILINEAR ? DRR_FEATURE_TRILINEAR
                                            : DRR_FEATURE_LIGHTFIELD;
}

}  // namespace drr::tools
