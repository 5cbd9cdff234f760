#include "train/distributed.h"

#include <torch/torch.h>

// Debian's libtorch is built with Gloo, but its headers only declare the Gloo group under this.
#ifndef USE_C10D_GLOO
#define USE_C10D_GLOO
#endif
#include <algorithm>
#include <cstdlib>
#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include "core/error.h"
#include "core/log.h"

namespace phasefusion::train {

namespace {

bool is_loopback(const std::string& host) {
    return host == "localhost" || host.rfind("127.", 0) == 0 || host == "::1";
}

// The network device Gloo binds: GLOO_SOCKET_IFNAME when set (as in PyTorch), loopback when rank 0
// is on this machine's loopback, else the address this host's name resolves to.
std::shared_ptr<::gloo::transport::Device> gloo_device(const std::string& master_addr) {
    if (const char* ifname = std::getenv("GLOO_SOCKET_IFNAME"); ifname && *ifname)
        return c10d::ProcessGroupGloo::createDeviceForInterface(ifname);
    if (is_loopback(master_addr)) return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
    return c10d::ProcessGroupGloo::createDefaultDevice();
}

}  // namespace

struct DistributedGroup::Impl {
    RankEnvironment env;
    std::chrono::milliseconds timeout;
    std::string component;
    c10::intrusive_ptr<c10d::Store> store;
    c10::intrusive_ptr<c10d::ProcessGroupGloo> group;
    AllreduceStats stats;
    long long n_ops = 0;

    // Buckets of parameter indices (reverse order: backward produces the last layers' gradients
    // first, as DDP buckets them), built once: the parameter list never changes.
    std::vector<std::vector<size_t>> buckets;
    std::vector<torch::Tensor> flat;  // [n] float per bucket
    std::vector<size_t> bucket_of;    // per parameter (kNoBucket: frozen)
    std::vector<int64_t> offset_of;   // per parameter, in its bucket
    std::vector<int64_t> numel_of;    // per parameter
    // Backward hooks (watch()): each parameter's gradient goes into its bucket as soon as autograd
    // has it, and a full bucket starts its all-reduce while backward goes on. Buckets start in index
    // order only, so every rank issues the same collectives in the same order.
    std::vector<uint8_t> reported;  // per parameter, this step
    std::vector<int> pending;       // per bucket: parameters still to report this step
    size_t next_launch = 0;
    std::vector<c10::intrusive_ptr<c10d::Work>> works;
    std::string hook_error;

    [[noreturn]] void fail(const std::string& what, const std::string& cause) const {
        std::string first_line = cause.substr(0, cause.find('\n'));
        while (!first_line.empty() && (first_line.back() == '.' || first_line.back() == '!'))
            first_line.pop_back();
        throw Error(
            ErrorKind::Internal, Where{},
            fmt::format("{}: rank {} of {}: {} failed: {}. Another rank died or did not answer within "
                        "--dist-timeout ({:.0f} s); the last checkpoint is kept: run the same command "
                        "again to resume from it",
                        component, env.rank, env.world_size, what, first_line,
                        std::chrono::duration<double>(timeout).count()));
    }

    // Runs one collective to completion or fails with the error above.
    template <typename Start>
    void run(const std::string& what, Start start) {
        ++n_ops;
        try {
            c10::intrusive_ptr<c10d::Work> work = start();
            work->wait(timeout);
        } catch (const Error&) {
            throw;
        } catch (const std::exception& e) {
            fail(what, e.what());
        }
    }

    void build_buckets(const std::vector<at::Tensor>& params, long long bucket_bytes) {
        bucket_of.assign(params.size(), kNoBucket);
        offset_of.assign(params.size(), 0);
        numel_of.assign(params.size(), 0);
        for (size_t k = 0; k < params.size(); ++k) numel_of[k] = params[k].numel();
        long long bytes = 0;
        // Frozen parameters (the word-vector table, a CLIP tower) never get a gradient: no slot.
        for (size_t k = params.size(); k-- > 0;) {
            if (!params[k].requires_grad()) continue;
            if (buckets.empty() || bytes >= bucket_bytes) {
                buckets.emplace_back();
                bytes = 0;
            }
            buckets.back().push_back(k);
            bytes += params[k].numel() * 4;
        }
        for (size_t b = 0; b < buckets.size(); ++b) {
            int64_t n = 0;
            for (size_t k : buckets[b]) {
                bucket_of[k] = b;
                offset_of[k] = n;
                n += params[k].numel();
            }
            flat.push_back(torch::zeros({n}, torch::kFloat));
        }
        reported.assign(params.size(), 0);
        pending.assign(buckets.size(), 0);
        reset_step();
    }

    static constexpr size_t kNoBucket = static_cast<size_t>(-1);

    void reset_step() {
        for (size_t k = 0; k < reported.size(); ++k) reported[k] = bucket_of[k] == kNoBucket;
        for (size_t b = 0; b < buckets.size(); ++b) pending[b] = static_cast<int>(buckets[b].size());
        next_launch = 0;
        works.clear();
    }

    // Starts the all-reduce of every bucket from next_launch on that is complete.
    void launch_ready() {
        while (next_launch < buckets.size() && pending[next_launch] == 0) {
            std::vector<at::Tensor> one = {flat[next_launch]};
            works.push_back(group->allreduce(one));  // asynchronous: Gloo's threads run it
            ++next_launch;
        }
    }

    // Puts parameter k's gradient (or zeros, when it has none) into its bucket.
    void report(size_t k, const at::Tensor* grad) {
        auto dst = flat[bucket_of[k]].narrow(0, offset_of[k], numel_of[k]);
        if (grad && grad->defined())
            dst.copy_(grad->reshape({-1}));
        else
            dst.zero_();
        reported[k] = 1;
        --pending[bucket_of[k]];
    }
};

DistributedGroup::DistributedGroup(const RankEnvironment& env, std::chrono::milliseconds timeout,
                                   std::string component)
    : impl_(std::make_unique<Impl>()) {
    impl_->env       = env;
    impl_->timeout   = timeout;
    impl_->component = std::move(component);
    try {
        c10d::TCPStoreOptions so;
        so.port       = static_cast<uint16_t>(env.master_port);
        so.isServer   = env.rank == 0;
        so.numWorkers = static_cast<size_t>(env.world_size);
        so.timeout    = timeout;
        auto tcp      = c10::make_intrusive<c10d::TCPStore>(env.master_addr, so);
        // A prefix of its own, so that other users of the same store (a launcher's) do not collide.
        impl_->store = c10::make_intrusive<c10d::PrefixStore>("phasefusion", tcp);
        auto options = c10d::ProcessGroupGloo::Options::create(timeout);
        options->devices.push_back(gloo_device(env.master_addr));
        impl_->group =
            c10::make_intrusive<c10d::ProcessGroupGloo>(impl_->store, env.rank, env.world_size, options);
    } catch (const std::exception& e) {
        std::string cause(e.what());
        throw Error(
            ErrorKind::Internal, Where{},
            fmt::format("{}: rank {} of {} could not join the group at {}:{} within {:.0f} s: {}. Start "
                        "every rank with the same MASTER_ADDR, MASTER_PORT and WORLD_SIZE (rank 0 "
                        "serves the rendezvous; a port in use needs another MASTER_PORT)",
                        impl_->component, env.rank, env.world_size, env.master_addr, env.master_port,
                        std::chrono::duration<double>(timeout).count(), cause.substr(0, cause.find('\n'))));
    }
    log::info(impl_->component, "rank {} of {} joined the group at {}:{} (Gloo, timeout {:.0f} s)", env.rank,
              env.world_size, env.master_addr, env.master_port,
              std::chrono::duration<double>(timeout).count());
}

DistributedGroup::~DistributedGroup() = default;

std::unique_ptr<DistributedGroup> DistributedGroup::join_if_parallel(
    const std::optional<RankEnvironment>& env, double timeout_s, std::string component) {
    if (!env || env->world_size <= 1) return nullptr;
    PF_EXPECT_INPUT(timeout_s >= 1, (Where{"", 0, "--dist-timeout"}), "must be at least 1 second");
    return std::make_unique<DistributedGroup>(
        *env, std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000)), std::move(component));
}

int DistributedGroup::rank() const {
    return impl_->env.rank;
}
int DistributedGroup::world_size() const {
    return impl_->env.world_size;
}
const AllreduceStats& DistributedGroup::stats() const {
    return impl_->stats;
}

void DistributedGroup::watch(const std::vector<at::Tensor>& params) {
    Impl& s = *impl_;
    if (s.buckets.empty()) s.build_buckets(params, kDefaultBucketBytes);
    for (size_t k = 0; k < params.size(); ++k) {
        if (!params[k].requires_grad()) continue;
        // A leaf's hook sees its whole gradient of this backward pass, once, before it is accumulated.
        params[k].register_hook([&s, k](const at::Tensor& grad) {
            torch::NoGradGuard no_grad;
            try {
                // A gradient that adds to one already there (zeroed by zero_grad, or none): the
                // value .grad will hold after this backward is what goes into the bucket.
                s.report(k, &grad);
                s.launch_ready();
            } catch (const std::exception& e) {
                if (s.hook_error.empty()) s.hook_error = e.what();
            }
            return at::Tensor();
        });
    }
}

void DistributedGroup::allreduce_gradients(const std::vector<at::Tensor>& params,
                                           std::vector<double>& scalars) {
    Impl& s       = *impl_;
    const auto t0 = std::chrono::steady_clock::now();
    if (s.buckets.empty()) s.build_buckets(params, kDefaultBucketBytes);
    torch::NoGradGuard no_grad;
    // Per parameter: does it have a gradient here; then the caller's scalars. Summed in double.
    auto extra = torch::zeros({static_cast<int64_t>(params.size() + scalars.size())}, torch::kDouble);
    auto* e    = extra.data_ptr<double>();
    for (size_t k = 0; k < params.size(); ++k) e[k] = params[k].grad().defined() ? 1.0 : 0.0;
    for (size_t k = 0; k < scalars.size(); ++k) e[params.size() + k] = scalars[k];
    double bytes = static_cast<double>(extra.numel()) * 8;
    for (const auto& f : s.flat) bytes += static_cast<double>(f.numel()) * 4;
    try {
        PF_CHECK(s.hook_error.empty(), "{}", s.hook_error);
        // What the hooks did not see: parameters outside this rank's graph, and every parameter
        // when nothing is watched. Their .grad (zeros after zero_grad, or none) is what counts.
        for (size_t k = 0; k < params.size(); ++k)
            if (!s.reported[k]) {
                const at::Tensor g = params[k].grad();
                s.report(k, &g);
            }
        s.launch_ready();
        std::vector<at::Tensor> one = {extra};
        s.works.push_back(s.group->allreduce(one));
        for (auto& w : s.works) w->wait(s.timeout);
    } catch (const Error&) {
        throw;
    } catch (const std::exception& ex) {
        s.fail(fmt::format("the gradient all-reduce (call {} of this run)", s.stats.n_calls + 1), ex.what());
    }
    s.n_ops += static_cast<long long>(s.works.size());
    for (size_t k = 0; k < params.size(); ++k) {
        if (e[k] == 0 || s.bucket_of[k] == Impl::kNoBucket) continue;  // no rank has a gradient for it
        auto src =
            s.flat[s.bucket_of[k]].narrow(0, s.offset_of[k], params[k].numel()).view(params[k].sizes());
        at::Tensor p = params[k];
        if (p.grad().defined())
            p.mutable_grad().copy_(src);
        else
            p.mutable_grad() = src.clone();
    }
    for (size_t k = 0; k < scalars.size(); ++k) scalars[k] = e[params.size() + k];
    s.reset_step();
    s.stats.n_calls += 1;
    s.stats.n_buckets      = static_cast<long long>(s.buckets.size());
    s.stats.bytes_per_call = bytes;
    s.stats.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<double> DistributedGroup::allreduce_sum(std::vector<double> values) {
    if (values.empty()) return values;
    auto t = torch::from_blob(values.data(), {static_cast<int64_t>(values.size())}, torch::kDouble).clone();
    impl_->run("an all-reduce", [&] {
        std::vector<at::Tensor> one = {t};
        return impl_->group->allreduce(one);
    });
    std::copy(t.data_ptr<double>(), t.data_ptr<double>() + t.numel(), values.begin());
    return values;
}

void DistributedGroup::broadcast_from_main(const std::vector<at::Tensor>& tensors) {
    torch::NoGradGuard no_grad;
    std::vector<at::Tensor> flat_parts;
    for (const auto& t : tensors) flat_parts.push_back(t.detach().reshape({-1}).to(torch::kFloat));
    auto flat = torch::cat(flat_parts);
    impl_->run("the broadcast of rank 0's weights", [&] {
        std::vector<at::Tensor> one = {flat};
        return impl_->group->broadcast(one);
    });
    int64_t at = 0;
    for (const auto& t : tensors) {
        at::Tensor dst = t;
        dst.copy_(flat.narrow(0, at, t.numel()).view(t.sizes()));
        at += t.numel();
    }
}

void DistributedGroup::barrier(const std::string& what) {
    impl_->run(what, [&] { return impl_->group->barrier(); });
}

}  // namespace phasefusion::train
