#pragma once

// Data-parallel training over libtorch's own c10d: a TCPStore rendezvous at rank 0 and a Gloo
// process group (CPU tensors; a CUDA libtorch would use NCCL through the same calls). The trainers
// use it to sum gradients over ranks in buckets, to agree on when to stop, and to make every rank
// start from rank 0's weights. Each collective fails after the group's timeout with an Error that
// names the rank and says how to resume, so a rank that dies or hangs never leaves the others
// waiting for ever.
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "train/rank_launcher.h"

namespace at {
class Tensor;
}

namespace phasefusion::train {

// What the gradient all-reduce moved and how long it took, over the calls so far.
struct AllreduceStats {
    long long n_calls     = 0;
    long long n_buckets   = 0;  // per call
    double bytes_per_call = 0;  // payload this rank sends into each call (gradients and scalars)
    double seconds        = 0;  // wall time inside allreduce_gradients: what backward did not hide
};

class DistributedGroup {
  public:
    // Joins the group of env.world_size ranks. `timeout` bounds the rendezvous and every collective;
    // `component` ("train-pae") starts the error messages.
    DistributedGroup(const RankEnvironment& env, std::chrono::milliseconds timeout, std::string component);
    ~DistributedGroup();
    DistributedGroup(const DistributedGroup&)            = delete;
    DistributedGroup& operator=(const DistributedGroup&) = delete;

    int rank() const;
    int world_size() const;
    bool is_main() const { return rank() == 0; }

    // Registers backward hooks on `params` (the same list allreduce_gradients gets, every step) so
    // that each bucket's all-reduce starts as soon as backward has produced its gradients, while
    // backward goes on with the earlier layers. Optional: without it the buckets start after
    // backward. The group must outlive the parameters' graph uses (the hooks point into it).
    void watch(const std::vector<at::Tensor>& params);

    // Sums the gradients of `params` over the ranks (flattened into buckets of about `bucket_bytes`,
    // one asynchronous SUM all-reduce per bucket, written back into .grad) and `scalars` with them.
    // A parameter that got a gradient on some rank gets the sum on every rank; one that got none
    // anywhere keeps none, so the optimiser treats it as a single process would.
    void allreduce_gradients(const std::vector<at::Tensor>& params, std::vector<double>& scalars);

    // Element-wise sum over the ranks.
    std::vector<double> allreduce_sum(std::vector<double> values);

    // Overwrites `tensors` on every rank with rank 0's values.
    void broadcast_from_main(const std::vector<at::Tensor>& tensors);

    void barrier(const std::string& what);

    const AllreduceStats& stats() const;

    static constexpr long long kDefaultBucketBytes = 4ll << 20;

    // The group for a trainer: none for one process (no launcher variables, or WORLD_SIZE=1).
    static std::unique_ptr<DistributedGroup> join_if_parallel(const std::optional<RankEnvironment>& env,
                                                              double timeout_s, std::string component);

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// The rows [begin, end) of a global batch of `batch` that `rank` of `world_size` computes: fixed
// contiguous slices that differ in size by at most one, in rank order.
struct BatchSlice {
    int begin = 0, end = 0;
};
inline BatchSlice batch_slice(int batch, int rank, int world_size) {
    auto at = [&](int r) { return static_cast<int>(static_cast<long long>(batch) * r / world_size); };
    return {at(rank), at(rank + 1)};
}

}  // namespace phasefusion::train
