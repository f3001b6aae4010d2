#include "nets/cae.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <ATen/Parallel.h>
#include <ATen/core/grad_mode.h>
#include <ATen/ops/addmm.h>
#include <ATen/ops/cat.h>
#include <ATen/ops/constant_pad_nd.h>
#include <ATen/ops/linear.h>
#include <ATen/ops/zeros.h>
#include <ATen/record_function.h>
#include <torch/autograd.h>
#include <torch/csrc/autograd/custom_function.h>
#include <torch/nn/init.h>
#include <torch/types.h>

#include "core/error.h"
#include "nets/kernels/attention.h"

namespace caerl::nets {

// ---------------------------------------------------------------------------------------------
// self-attention

SelfAttentionImpl::SelfAttentionImpl(std::int64_t channels, std::int64_t heads) : channels_(channels), heads_(heads) {
  CAERL_CHECK(channels % heads == 0, "CAE encoder: channels (", channels, ") must be divisible by heads (", heads, ")");
  in_proj_weight = register_parameter("in_proj_weight", torch::empty({3 * channels, channels}));
  in_proj_bias = register_parameter("in_proj_bias", torch::zeros({3 * channels}));
  out_proj_weight = register_parameter("out_proj_weight", torch::empty({channels, channels}));
  out_proj_bias = register_parameter("out_proj_bias", torch::zeros({channels}));
  // as torch::nn::MultiheadAttention: xavier-uniform in-projection, Linear-style out-projection
  torch::nn::init::xavier_uniform_(in_proj_weight);
  torch::nn::init::kaiming_uniform_(out_proj_weight, std::sqrt(5.0));
}

namespace {

// Memory reused from call to call for internal tensors of the attention block (the packed
// projection qkv [B, L, 3C] and its gradient, the residual sum and its gradient): writing freshly
// allocated memory costs first-touch page faults (glibc gives large freed blocks back to the
// kernel and maps them again later; faults are slow in a VM), which took longer than the kernels
// themselves. A buffer is handed out again only once nothing else holds it or a view of it
// (tensor and storage use count 1: the engine has consumed the gradient, the graph that saved the
// tensor is gone), so it is never shared. Per thread; at most kMaxBuffers (beyond that, plain
// allocations), as many as are in use at once (about a dozen for cae_td3's update).
torch::Tensor reusable(at::IntArrayRef sizes, const at::TensorOptions& options) {
  thread_local std::vector<torch::Tensor> pool;
  constexpr std::size_t kMaxBuffers = 64;
  auto idle = [](const torch::Tensor& t) { return t.use_count() == 1 && t.storage().use_count() == 1; };
  for (const auto& t : pool) {
    if (t.sizes() == sizes && t.dtype() == options.dtype() && idle(t)) return t;
  }
  auto fresh = torch::empty(sizes, options);
  if (pool.size() < kMaxBuffers) pool.push_back(fresh);
  return fresh;
}

// o [B, L, C] and the attention weights p: none (nothing allocated: a 1.6 MB p per call, even
// untouched, made glibc shrink and regrow its heap, ~1000 extra page faults per update), p
// [B, H, L, L] (kept for a figure) or lane-major (for the backward; nets/kernels/attention.h). The
// lane-major kernels run for every batch but the smallest (acting), where a 16-sample tile would be
// mostly empty; both give the same bits. Both kernels run inside a named RecordFunction with qkv as
// input, so that profilers and the FLOP counter of `caerl bench update` (src/bench/update_bench.cpp)
// see them: "caerl::attention_forward" / "caerl::attention_backward".
enum class Weights { none, rows, lanes };
constexpr std::int64_t kTilesPerTask = 2;  // the lane-major kernels' grain over the batch (32 samples)

std::pair<torch::Tensor, torch::Tensor> attention_forward(const torch::Tensor& qkv_in, const torch::Tensor& mask_in,
                                                          std::int64_t heads, Weights keep) {
  CAERL_CHECK(qkv_in.dim() == 3 && qkv_in.size(2) % (3 * heads) == 0 && qkv_in.scalar_type() == at::kFloat,
              "attention: expected float qkv [B, L, 3 * heads * dh], got ", qkv_in.sizes());
  const auto qkv = qkv_in.contiguous();
  RECORD_FUNCTION("caerl::attention_forward", std::vector<c10::IValue>({qkv}));
  const auto B = qkv.size(0), L = qkv.size(1), C = qkv.size(2) / 3;
  constexpr auto T = kernels::kLaneTile;
  const auto tiles = (B + T - 1) / T;
  const bool lanes = keep == Weights::lanes || (keep == Weights::none && B >= T / 2);
  auto o = torch::empty({B, L, C}, qkv.options());
  torch::Tensor p;
  if (keep == Weights::rows) p = torch::empty({B, heads, L, L}, qkv.options());
  if (keep == Weights::lanes) p = torch::empty({tiles, heads, L, L, T}, qkv.options());
  CAERL_CHECK(!mask_in.defined() || (mask_in.sizes() == at::IntArrayRef({B, L}) && mask_in.scalar_type() == at::kFloat),
              "attention: expected a float key mask [", B, ", ", L, "], got ", mask_in.sizes());
  const torch::Tensor mask = mask_in.defined() ? mask_in.contiguous() : mask_in;
  const float* M = mask.defined() ? mask.data_ptr<float>() : nullptr;
  float* P = p.defined() ? p.data_ptr<float>() : nullptr;
  const float* Q = qkv.data_ptr<float>();
  float* O = o.data_ptr<float>();
  // samples are independent: split over torch's intra-op threads (one with train.threads = 1);
  // each sample's arithmetic is the same whatever the split, so results do not depend on it
  if (lanes) {
    at::parallel_for(0, tiles, kTilesPerTask, [&](std::int64_t t0, std::int64_t t1) {
      const auto b0 = t0 * T, b1 = std::min(B, t1 * T);
      kernels::attention_forward_lanes(Q + b0 * L * 3 * C, M != nullptr ? M + b0 * L : nullptr, O + b0 * L * C,
                                       P != nullptr ? P + t0 * heads * L * L * T : nullptr, b1 - b0, L, C, heads);
    });
  } else {
    at::parallel_for(0, B, kTilesPerTask * T, [&](std::int64_t b0, std::int64_t b1) {
      kernels::attention_forward(Q + b0 * L * 3 * C, M != nullptr ? M + b0 * L : nullptr, O + b0 * L * C,
                                 P != nullptr ? P + b0 * heads * L * L : nullptr, b1 - b0, L, C, heads);
    });
  }
  return {o, p};
}

// dL/dqkv [B, L, 3C] (in reused memory) from qkv, the lane-major weights p and go = dL/do [B, L, C]
torch::Tensor attention_backward(const torch::Tensor& qkv, const torch::Tensor& p, const torch::Tensor& go_in,
                                 std::int64_t heads) {
  RECORD_FUNCTION("caerl::attention_backward", std::vector<c10::IValue>({qkv}));
  const auto go = go_in.contiguous();
  const auto B = qkv.size(0), L = qkv.size(1), C = qkv.size(2) / 3;
  constexpr auto T = kernels::kLaneTile;
  auto d = reusable(qkv.sizes(), qkv.options());  // every element written
  const float *Q = qkv.data_ptr<float>(), *P = p.data_ptr<float>(), *G = go.data_ptr<float>();
  float* D = d.data_ptr<float>();
  at::parallel_for(0, (B + T - 1) / T, kTilesPerTask, [&](std::int64_t t0, std::int64_t t1) {
    const auto b0 = t0 * T, b1 = std::min(B, t1 * T);
    kernels::attention_backward_lanes(Q + b0 * L * 3 * C, P + t0 * heads * L * L * T, G + b0 * L * C,
                                      D + b0 * L * 3 * C, b1 - b0, L, C, heads);
  });
  return d;
}

// autograd::Function cannot take an undefined tensor argument: the key mask crosses into the
// nodes as an optional, and comes out as an undefined tensor when there is none
c10::optional<torch::Tensor> optional_mask(const torch::Tensor& mask) {
  return mask.defined() ? c10::optional<torch::Tensor>(mask) : c10::nullopt;
}
torch::Tensor mask_or_none(const c10::optional<torch::Tensor>& mask) {
  return mask.has_value() ? *mask : torch::Tensor();
}

struct AttentionFn : public torch::autograd::Function<AttentionFn> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& qkv_in,
                               const c10::optional<torch::Tensor>& mask_in, std::int64_t heads) {
    const auto qkv = qkv_in.contiguous();
    auto [o, p] = attention_forward(qkv, mask_or_none(mask_in), heads, Weights::lanes);
    ctx->save_for_backward({qkv, p});
    ctx->saved_data["heads"] = heads;
    return o;
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto &qkv = saved[0], &p = saved[1];
    return {attention_backward(qkv, p, grads[0], ctx->saved_data["heads"].toInt()), torch::Tensor(), torch::Tensor()};
  }
};

// qkv = x W_in^T + b_in (into reused memory), then the attention: the in-projection inside the
// node, so that qkv is not a graph tensor. Gradients as AddmmBackward0 would give them (the same
// products): dx = D W_in, dW_in = D^T x, db_in = sum_rows D, with D = dL/dqkv.
torch::Tensor in_projection(const torch::Tensor& x, const torch::Tensor& w, const torch::Tensor& b) {
  const auto B = x.size(0), L = x.size(1), C = x.size(2);
  auto qkv = reusable({B, L, w.size(0)}, x.options());
  auto out = qkv.view({B * L, w.size(0)});
  at::addmm_out(out, b, x.view({B * L, C}), w.t());  // as at::linear on a contiguous [B, L, C]
  return qkv;
}

struct ProjectedAttentionFn : public torch::autograd::Function<ProjectedAttentionFn> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x_in, const torch::Tensor& w,
                               const torch::Tensor& b, const c10::optional<torch::Tensor>& mask_in,
                               std::int64_t heads) {
    const auto x = x_in.contiguous();
    const auto qkv = in_projection(x, w, b);
    auto [o, p] = attention_forward(qkv, mask_or_none(mask_in), heads, Weights::lanes);
    ctx->save_for_backward({x, w, qkv, p});
    ctx->saved_data["heads"] = heads;
    return o;
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto &x = saved[0], &w = saved[1], &qkv = saved[2], &p = saved[3];
    const auto B = qkv.size(0), L = qkv.size(1), C = qkv.size(2) / 3;
    const auto d = attention_backward(qkv, p, grads[0], ctx->saved_data["heads"].toInt());
    const auto d2 = d.view({B * L, 3 * C});
    torch::Tensor dx, dw, db;
    if (ctx->needs_input_grad(0)) dx = d2.mm(w).view({B, L, C});
    if (ctx->needs_input_grad(1)) dw = d2.t().mm(x.view({B * L, C}));
    if (ctx->needs_input_grad(2)) db = d2.sum(0);
    return {dx, dw, db, torch::Tensor(), torch::Tensor()};
  }
};

// y = LayerNorm(x + a) over the last dimension (weight w, bias b): the sum r goes to reused
// memory and is saved, instead of being a graph tensor; the backward reads dy with its strides
// (the mean pooling's gradient is an expanded [B, 1, C] row) and gives the same dr to x and a
struct ResidualNormFn : public torch::autograd::Function<ResidualNormFn> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x, const torch::Tensor& a,
                               const torch::Tensor& w, const torch::Tensor& b, double eps) {
    auto [y, r, stats] = run(x, a, w, b, eps);
    ctx->save_for_backward({r, w, stats});
    return y;
  }

  static std::tuple<torch::Tensor, torch::Tensor, torch::Tensor> run(const torch::Tensor& x_in,
                                                                     const torch::Tensor& a_in,
                                                                     const torch::Tensor& w_in,
                                                                     const torch::Tensor& b_in, double eps) {
    const auto x = x_in.contiguous(), a = a_in.contiguous(), w = w_in.contiguous(), b = b_in.contiguous();
    const auto C = x.size(-1), N = x.numel() / C;
    auto r = reusable(x.sizes(), x.options());
    auto y = torch::empty(x.sizes(), x.options());
    auto stats = torch::empty({N, 2}, x.options());
    kernels::residual_norm_forward(x.data_ptr<float>(), a.data_ptr<float>(), w.data_ptr<float>(), b.data_ptr<float>(),
                                   r.data_ptr<float>(), y.data_ptr<float>(), stats.data_ptr<float>(), N, C,
                                   static_cast<float>(eps));
    return {y, r, stats};
  }

  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx,
                                               torch::autograd::tensor_list grads) {
    const auto saved = ctx->get_saved_variables();
    const auto &r = saved[0], &w = saved[1], &stats = saved[2];
    auto dy = grads[0];
    const auto C = r.size(2), L = r.size(1), N = r.numel() / C;
    if (dy.stride(2) != 1) dy = dy.contiguous();
    auto dr = reusable(r.sizes(), r.options());  // every element written
    auto dw = torch::empty({C}, r.options()), db = torch::empty({C}, r.options());
    kernels::residual_norm_backward(r.data_ptr<float>(), stats.data_ptr<float>(), w.contiguous().data_ptr<float>(),
                                    dy.data_ptr<float>(), dy.stride(0), dy.stride(1), L, dr.data_ptr<float>(),
                                    dw.data_ptr<float>(), db.data_ptr<float>(), N, C);
    return {dr, dr, dw, db, torch::Tensor()};
  }
};

}  // namespace

torch::Tensor residual_layer_norm(const torch::Tensor& x, const torch::Tensor& a, const torch::Tensor& weight,
                                  const torch::Tensor& bias, double eps) {
  CAERL_CHECK(x.dim() == 3 && x.sizes() == a.sizes() && x.scalar_type() == at::kFloat &&
                  a.scalar_type() == at::kFloat && weight.numel() == x.size(2) && bias.numel() == x.size(2),
              "residual_layer_norm: expected float x, a [B, L, C] and weight, bias [C], got ", x.sizes(), ", ",
              a.sizes(), ", ", weight.sizes(), ", ", bias.sizes());
  if (at::GradMode::is_enabled() &&
      (x.requires_grad() || a.requires_grad() || weight.requires_grad() || bias.requires_grad())) {
    return ResidualNormFn::apply(x, a, weight, bias, eps);
  }
  return std::get<0>(ResidualNormFn::run(x, a, weight, bias, eps));
}

torch::Tensor packed_attention(const torch::Tensor& qkv, const torch::Tensor& key_mask, std::int64_t heads) {
  // without a gradient to compute, the kernel alone (no autograd node, P not written)
  if (!(at::GradMode::is_enabled() && qkv.requires_grad()))
    return attention_forward(qkv, key_mask, heads, Weights::none).first;
  return AttentionFn::apply(qkv, optional_mask(key_mask), heads);
}

torch::Tensor SelfAttentionImpl::forward(const torch::Tensor& x, const torch::Tensor& key_mask) {
  CAERL_CHECK(x.dim() == 3 && x.size(2) == channels_ && x.scalar_type() == at::kFloat,
              "attention: expected float [B, L, ", channels_, "], got ", x.sizes());
  // one matmul for q, k, v side by side: qkv [B, L, 3C], then packed_attention -> [B, L, C]; the
  // two in one autograd node (ProjectedAttentionFn), or without a node when no gradient is needed
  torch::Tensor o;
  if (sink_ != nullptr) {  // the weights are wanted: the same kernel, keeping them (no gradient)
    torch::NoGradGuard no_grad;
    auto [out, p] =
        attention_forward(in_projection(x.contiguous(), in_proj_weight, in_proj_bias), key_mask, heads_, Weights::rows);
    sink_->push_back(p);
    return at::linear(out, out_proj_weight, out_proj_bias);
  }
  if (at::GradMode::is_enabled() &&
      (x.requires_grad() || in_proj_weight.requires_grad() || in_proj_bias.requires_grad())) {
    o = ProjectedAttentionFn::apply(x, in_proj_weight, in_proj_bias, optional_mask(key_mask), heads_);
  } else {
    o = attention_forward(in_projection(x.contiguous(), in_proj_weight, in_proj_bias), key_mask, heads_, Weights::none)
            .first;
  }
  return at::linear(o, out_proj_weight, out_proj_bias);
}

// ---------------------------------------------------------------------------------------------
// encoder

namespace {
std::int64_t tokens_of(const CaeEncoderOptions& o) { return o.grid_tokens ? o.steps * o.features : o.steps; }

// every entry of the mask is 1 (a float mask; anything else takes the general path)
bool all_valid(const torch::Tensor& mask) {
  if (mask.scalar_type() != at::kFloat) return false;
  const auto m = mask.contiguous();
  const float* p = m.data_ptr<float>();
  for (std::int64_t i = 0, n = m.numel(); i < n; ++i) {
    if (p[i] != 1.0f) return false;
  }
  return true;
}

torch::Tensor uniform_param(torch::nn::Module& m, const std::string& name, at::IntArrayRef shape, double fan_in) {
  const double bound = 1.0 / std::sqrt(fan_in);
  return m.register_parameter(name, torch::empty(shape).uniform_(-bound, bound));
}
}  // namespace

CaeEncoderImpl::CaeEncoderImpl(const CaeEncoderOptions& o) : o_(o) {
  CAERL_CHECK(o.kernel_time >= 1 && o.kernel_feature >= 1, "CAE encoder: kernels must be >= 1");
  const auto C = o.channels;
  // Conv2d's default init: U(-1/sqrt(fan_in), 1/sqrt(fan_in)) for weights and biases
  time_weight_ = uniform_param(*this, "time_weight", {C, o.kernel_time}, static_cast<double>(o.kernel_time));
  time_bias_ = uniform_param(*this, "time_bias", {C}, static_cast<double>(o.kernel_time));
  feature_weight_ =
      uniform_param(*this, "feature_weight", {o.kernel_feature, C}, static_cast<double>(o.kernel_feature));
  feature_bias_ = uniform_param(*this, "feature_bias", {C}, static_cast<double>(o.kernel_feature));
  pointwise_ = register_module("pointwise", torch::nn::Linear(C, C));
  // inside_[d][k] = 1 when feature position d + k - pf lies in the grid (zero padding elsewhere)
  std::vector<float> inside(static_cast<std::size_t>(o.features * o.kernel_feature), 0.0f);
  const auto pf = (o.kernel_feature - 1) / 2;
  for (std::int64_t d = 0; d < o.features; ++d) {
    for (std::int64_t k = 0; k < o.kernel_feature; ++k) {
      const auto e = d + k - pf;
      if (e >= 0 && e < o.features) inside[static_cast<std::size_t>(d * o.kernel_feature + k)] = 1.0f;
    }
  }
  inside_ = register_buffer("inside", torch::tensor(inside).view({o.features, o.kernel_feature}));
  // patch_index_[(t * D + d) * kt * kf + j * kf + k]: where tap (j, k) of grid cell (t, d) reads
  // x flattened to T * D, or T * D (a zero) outside the grid; a constant, not a buffer
  {
    const auto T = o.steps, D = o.features, kt = o.kernel_time, kf = o.kernel_feature;
    const auto pt = (kt - 1) / 2;
    std::vector<std::int64_t> index;
    index.reserve(static_cast<std::size_t>(T * D * kt * kf));
    for (std::int64_t t = 0; t < T; ++t) {
      for (std::int64_t d = 0; d < D; ++d) {
        for (std::int64_t j = 0; j < kt; ++j) {
          for (std::int64_t k = 0; k < kf; ++k) {
            const auto tt = t + j - pt, dd = d + k - pf;
            index.push_back(tt >= 0 && tt < T && dd >= 0 && dd < D ? tt * D + dd : T * D);
          }
        }
      }
    }
    patch_index_ = torch::tensor(index, torch::kLong);
  }
  if (o.positional) {
    positional_ = register_parameter("positional", torch::empty({tokens_of(o), C}).normal_(0.0, 0.02));
  }
  for (std::int64_t i = 0; i < o.attention_layers; ++i) {
    attention_.push_back(register_module("attention" + std::to_string(i), SelfAttention(C, o.heads)));
    attention_norm_.push_back(
        register_module("attention_norm" + std::to_string(i), torch::nn::LayerNorm(torch::nn::LayerNormOptions({C}))));
  }
  project_ = register_module("project", torch::nn::Linear(C, o.out));
  out_norm_ = register_module("out_norm", torch::nn::LayerNorm(torch::nn::LayerNormOptions({o.out})));
}

void CaeEncoderImpl::record_attention(std::vector<torch::Tensor>* sink) {
  CAERL_CHECK(!attention_.empty(), "CAE encoder: no attention layer (algo.cae.attention_layers 0)");
  attention_.front()->record_weights(sink);
}

torch::Tensor CaeEncoderImpl::conv_features(const torch::Tensor& x) {
  const auto B = x.size(0), T = x.size(1), D = x.size(2), C = o_.channels;
  CAERL_CHECK(T == o_.steps && D == o_.features, "CAE encoder: expected [B, ", o_.steps, ", ", o_.features,
              "], got [B, ", T, ", ", D, "]");
  const auto kt = o_.kernel_time, kf = o_.kernel_feature;

  // 1. depthwise-separable convolution on the T x D grid, "same" zero padding:
  //      h = depthwise conv along time, 1 -> C channels (kernel kt x 1: each filter sees one column)
  //      y = depthwise conv along the features, per channel (kernel 1 x kf: one row), of h
  //      z = ReLU(pointwise 1 x 1 conv mixing channels, of y)
  //    The three are linear before the ReLU, so they are evaluated exactly as one matmul of the
  //    kt x kf input patches with the composed kernel Wp diag(wf_k * wt_j) (same parameters, same
  //    function, one kernel instead of a dozen; checked against the layer-by-layer form in tests).
  //    The patches come from one gather: P[b, t, d, j*kf + k] = x[b, t + j - pt, d + k - pf], read
  //    from x flattened with a zero appended (patch_index_ points there outside the grid).
  const auto xf = at::constant_pad_nd(x.reshape({B, T * D}), {0, 1});        // [B, T*D + 1]
  const auto P = xf.index_select(1, patch_index_).view({B, T, D, kt * kf});  // [B, T, D, kt * kf]
  // composed kernel: A[c', j*kf+k] = sum_c Wp[c', c] wf[k, c] wt[c, j]
  const auto K = (time_weight_.unsqueeze(2) * feature_weight_.t().unsqueeze(1)).reshape({C, kt * kf});
  const auto A = pointwise_->weight.matmul(K);  // [C, kt * kf]
  // bias: h's bias reaches y only where the feature-shifted position is inside the grid
  const auto y_bias = inside_.matmul(feature_weight_ * time_bias_) + feature_bias_;  // [D, C]
  const auto z_bias = at::linear(y_bias, pointwise_->weight, pointwise_->bias);      // [D, C]
  auto z = at::linear(P, A);                                                         // [B, T, D, C]
  z.add_(z_bias);  // in place: neither the product's backward nor the sum's needs z
  return z.relu_();
}

torch::Tensor CaeEncoderImpl::forward(const torch::Tensor& x, const torch::Tensor& mask) {
  const auto B = x.size(0), T = x.size(1), D = x.size(2), C = o_.channels;
  const auto z = conv_features(x);  // [B, T, D, C]
  // No padded step (always so with random_prefix windows): the masking below would add 0 to the
  // attention scores and weight every token by 1, so it is skipped (the same values, bit for bit).
  const bool full = all_valid(mask);

  // tokens: every grid cell (both axes) or one per time step. [B, L, C]
  torch::Tensor tokens, valid;  // valid [B, L] (not when full)
  if (o_.grid_tokens) {
    tokens = z.reshape({B, T * D, C});
    if (!full) valid = mask.unsqueeze(2).expand({B, T, D}).reshape({B, T * D});
  } else {
    tokens = z.mean(2);
    valid = mask;
  }
  if (o_.positional) tokens = tokens + positional_;

  // 2. multi-head self-attention across all tokens, residual + LayerNorm; padded steps are
  //    masked out as keys
  const auto key_mask = full ? torch::Tensor() : (1.0 - valid) * -1e9;  // [B, L] (undefined: none)
  for (std::size_t i = 0; i < attention_.size(); ++i) {
    auto& norm = attention_norm_[i];
    const auto attended = attention_[i]->forward(tokens, key_mask);
    tokens = norm->weight.defined()
                 ? residual_layer_norm(tokens, attended, norm->weight, norm->bias, norm->options.eps())
                 : norm->forward(tokens + attended);
  }

  // 3. pooling over the valid tokens, then Linear + LayerNorm: the compact history feature
  torch::Tensor pooled;
  if (full) {
    pooled = o_.max_pooling ? std::get<0>(tokens.max(1)) : tokens.sum(1) / static_cast<double>(tokens.size(1));
  } else {
    const auto w = valid.unsqueeze(2);  // [B, L, 1]
    if (o_.max_pooling) {
      pooled = std::get<0>((tokens + (1.0 - w) * -1e9).max(1));
    } else {
      pooled = (tokens * w).sum(1) / w.sum(1).clamp_min(1.0);
    }
  }
  return out_norm_->forward(project_->forward(pooled));  // [B, F]
}

// ---------------------------------------------------------------------------------------------
// actor and critics

namespace {
CaeEncoderOptions stream(CaeEncoderOptions e, std::int64_t steps, std::int64_t features) {
  e.steps = steps;
  e.features = features;
  return e;
}
torch::nn::LayerNorm layer_norm(std::int64_t n) { return torch::nn::LayerNorm(torch::nn::LayerNormOptions({n})); }
}  // namespace

CaeActor::CaeActor(const CaeNetOptions& o) : o_(o) {
  const auto W = o.history + 1, F = o.encoder.out;
  const auto enc_features = o.variant == 1 ? o.obs_dim + o.act_dim : o.obs_dim;
  encoder_ = register_module("encoder", CaeEncoder(stream(o.encoder, W, enc_features)));
  norm_ = register_module("norm", layer_norm(F + o.obs_dim));
  const auto out = o.variant == 2 ? W * o.act_dim : o.act_dim;
  mlp_ = register_module("mlp", Mlp(MlpOptions{F + o.obs_dim, o.hidden, out}));
}

torch::Tensor CaeActor::all_actions(const torch::Tensor& obs, const torch::Tensor& past_act,
                                    const torch::Tensor& mask) {
  const auto B = obs.size(0), W = obs.size(1);
  torch::Tensor x = obs;  // [B, W, D]
  if (o_.variant == 1) {
    // observation-action history; the current action is unknown: zeros at position W - 1
    x = at::cat({obs, at::cat({past_act, at::zeros({B, 1, o_.act_dim}, obs.options())}, 1)}, 2);
  }
  const auto feat = encoder_->forward(x, mask);                                         // [B, F]
  const auto current = obs.select(1, W - 1);                                            // o_t [B, D]
  const auto out = squash(mlp_->forward(norm_->forward(at::cat({feat, current}, 1))));  // [B, W A or A]
  return o_.variant == 2 ? out.view({B, W, o_.act_dim}) : out.unsqueeze(1);             // [B, W or 1, A]
}

torch::Tensor CaeActor::forward(const torch::Tensor& obs, const torch::Tensor& past_act, const torch::Tensor& mask) {
  const auto all = all_actions(obs, past_act, mask);
  return all.select(1, all.size(1) - 1);  // a_t [B, A]
}

torch::Tensor CaeActor::policy_window(const torch::Tensor& obs, const torch::Tensor& past_act,
                                      const torch::Tensor& mask, const torch::Tensor& last_noise) {
  if (o_.variant != 2) return ActorBase::policy_window(obs, past_act, mask, last_noise);
  // variant 2: the actor generates the whole window; noise on the action it takes
  auto all = all_actions(obs, past_act, mask);  // [B, W, A]
  if (!last_noise.defined()) return all;
  const auto W = all.size(1);
  const auto last = (all.select(1, W - 1) + last_noise).clamp(-1.0, 1.0);
  return at::cat({all.slice(1, 0, W - 1), last.unsqueeze(1)}, 1);
}

torch::Tensor CaeActor::replay_window(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) {
  if (o_.variant != 2) return act;
  // variant 2: history actions generated by the actor, the stored a_t last
  const auto W = act.size(1);
  const auto all = all_actions(obs, act.slice(1, 0, W - 1), mask);
  return at::cat({all.slice(1, 0, W - 1), act.slice(1, W - 1, W)}, 1);
}

std::int64_t CaeActor::encoder_params() const { return count_params(*encoder_); }

CaeCriticImpl::CaeCriticImpl(const CaeNetOptions& o) : o_(o) {
  const auto W = o.history + 1, F = o.encoder.out;
  std::int64_t in = F;
  if (o.variant == 1) {
    obs_encoder_ = register_module("encoder", CaeEncoder(stream(o.encoder, W, o.obs_dim + o.act_dim)));
    in += o.act_dim;  // a_t
  } else {
    obs_encoder_ = register_module("obs_encoder", CaeEncoder(stream(o.encoder, W, o.obs_dim)));
    if (o.variant == 0 && o.action_history) {
      act_encoder_ = register_module("act_encoder", CaeEncoder(stream(o.encoder, W, o.act_dim)));
      in += F + o.act_dim;  // CAE_act(ā_t), a_t
    } else if (o.variant == 2) {
      in += W * o.act_dim;  // the whole action window, no action encoder
    } else {
      in += o.act_dim;  // a_t only (CAE-TD3-FO, variant 3)
    }
  }
  norm_ = register_module("norm", layer_norm(in));
  mlp_ = register_module("mlp", Mlp(MlpOptions{in, o.hidden, 1}));
}

torch::Tensor CaeCriticImpl::forward(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask,
                                     bool obs_grad) {
  const auto B = obs.size(0), W = obs.size(1);
  const auto a_t = act.select(1, W - 1);  // [B, A]
  std::vector<torch::Tensor> parts;
  if (o_.variant == 1) {
    parts = {obs_encoder_->forward(at::cat({obs, act}, 2), mask), a_t};
  } else if (obs_grad) {
    parts.push_back(obs_encoder_->forward(obs, mask));
  } else {
    torch::NoGradGuard no_grad;
    parts.push_back(obs_encoder_->forward(obs, mask));
  }
  if (o_.variant != 1) {
    if (act_encoder_) {
      parts.push_back(act_encoder_->forward(act, mask));
      parts.push_back(a_t);
    } else if (o_.variant == 2) {
      parts.push_back(act.reshape({B, W * o_.act_dim}));
    } else {
      parts.push_back(a_t);
    }
  }
  return mlp_->forward(norm_->forward(at::cat(parts, 1)));  // [B, 1]
}

CaeTwinCritic::CaeTwinCritic(const CaeNetOptions& o) {
  q1_ = register_module("q1", CaeCritic(o));
  q2_ = register_module("q2", CaeCritic(o));
}

std::pair<torch::Tensor, torch::Tensor> CaeTwinCritic::forward(const torch::Tensor& obs, const torch::Tensor& act,
                                                               const torch::Tensor& mask) {
  return {q1_->forward(obs, act, mask), q2_->forward(obs, act, mask)};
}

torch::Tensor CaeTwinCritic::q1(const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) {
  // the actor loss: its gradient reaches the actor through act only, so the observation
  // encoder (which does not see act, except in variant 1) runs without an autograd graph
  return q1_->forward(obs, act, mask, /*obs_grad=*/false);
}

torch::Tensor CaeTwinCritic::q(int i, const torch::Tensor& obs, const torch::Tensor& act, const torch::Tensor& mask) {
  CAERL_CHECK(i == 0 || i == 1, "twin critic: no Q", i + 1);
  return (i == 0 ? q1_ : q2_)->forward(obs, act, mask);
}

std::int64_t CaeTwinCritic::single_critic_params() const { return count_params(*q1_); }

}  // namespace caerl::nets
