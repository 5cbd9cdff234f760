#pragma once

// Adam and AdamW moments in and out of a checkpoint bundle, so that a resumed run takes exactly
// the steps an uninterrupted one would. Entries are "optimizer.I.exp_avg" and ".exp_avg_sq" for
// the I-th parameter; a parameter without state (never stepped) has none.
#include <torch/torch.h>

#include <string>
#include <utility>
#include <vector>

#include "io/bundle_file.h"
#include "phase/pae_model_file.h"

namespace phasefusion::phase {

// libtorch keys optimiser state by the parameter's TensorImpl address, printed.
inline std::string adam_state_key(const torch::Tensor& p) {
    return c10::guts::to_string(p.unsafeGetTensorImpl());
}

// State: torch::optim::AdamParamState or AdamWParamState.
template <class State>
std::vector<std::pair<std::string, torch::Tensor>> adam_moments(torch::optim::Optimizer& optimizer,
                                                                const std::vector<torch::Tensor>& params) {
    std::vector<std::pair<std::string, torch::Tensor>> out;
    for (size_t i = 0; i < params.size(); ++i) {
        auto it = optimizer.state().find(adam_state_key(params[i]));
        if (it == optimizer.state().end()) continue;
        auto& st = static_cast<State&>(*it->second);
        out.emplace_back("optimizer." + std::to_string(i) + ".exp_avg", st.exp_avg());
        out.emplace_back("optimizer." + std::to_string(i) + ".exp_avg_sq", st.exp_avg_sq());
    }
    return out;
}

// The moments adam_moments wrote, at optimiser step `step`.
template <class State>
void restore_adam_moments(const io::BundleReader& r, torch::optim::Optimizer& optimizer,
                          const std::vector<torch::Tensor>& params, int64_t step) {
    for (size_t i = 0; i < params.size(); ++i) {
        const std::string base = "optimizer." + std::to_string(i);
        if (!r.has(base + ".exp_avg")) continue;
        auto st = std::make_unique<State>();
        st->exp_avg(torch::zeros_like(params[i]));
        st->exp_avg_sq(torch::zeros_like(params[i]));
        load_tensor(r, base + ".exp_avg", st->exp_avg());
        load_tensor(r, base + ".exp_avg_sq", st->exp_avg_sq());
        st->step(step);
        optimizer.state()[adam_state_key(params[i])] = std::move(st);
    }
}

}  // namespace phasefusion::phase
