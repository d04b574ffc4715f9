// The cVAE networks, their training and their use as policies: every line
// that touches libtorch is in this file (docs/LEARNING.md).
#include <torch/script.h>
#include <torch/torch.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numeric>
#include <sstream>
#include <thread>
#include <unordered_map>

#include "core/learn/prior.h"
#include "core/tasks/tabletop_setup.h"
#include "core/util/atomic_file.h"
#include "core/util/log.h"
#include "core/util/rng.h"

namespace pac {
namespace {

namespace nn = torch::nn;
constexpr const char* kFormat = "pacstudio-prior-1";

// ---------- networks ----------

// Expected image coordinates (x, y in [-1, 1]) of each channel's softmax: [N, C, H, W] -> [N, 2C].
torch::Tensor SpatialSoftmax(const torch::Tensor& x) {
  const auto n = x.size(0), c = x.size(1), h = x.size(2), w = x.size(3);
  const torch::Tensor p = torch::softmax(x.reshape({n, c, h * w}), -1).reshape({n, c, h, w});
  const torch::Tensor xs = torch::linspace(-1.0, 1.0, w, x.options());
  const torch::Tensor ys = torch::linspace(-1.0, 1.0, h, x.options());
  const torch::Tensor ex = (p.sum(2) * xs).sum(-1);  // [N, C]
  const torch::Tensor ey = (p.sum(3) * ys).sum(-1);
  return torch::cat({ex, ey}, 1);
}

// Convolutions then a spatial softmax: an image's keypoint features. Nav's
// RGB-D goes through two such branches, one for depth and one for RGB
// (the paper's separate CNNs, docs/LEARNING.md), whose keypoints are concatenated.
struct ImageNetImpl : nn::Module {
  explicit ImageNetImpl(const PriorArch& a) {
    int first = 0;
    for (const auto& spec : a.image_branches) first += AddBranch(first, spec);
    if (first != a.image_channels) {
      throw PriorError("the image branches take " + std::to_string(first) + " channels, the " + a.task + " images have " +
                       std::to_string(a.image_channels));
    }
  }
  // "C:WxK/S,WxK/S,...": C input channels, then convolutions of width W, kernel K, stride S (default 1).
  int AddBranch(int first_channel, const std::string& spec) {
    const auto bad = [&] { return PriorError("image branch '" + spec + "' is not C:WxK/S,..."); };
    const auto colon = spec.find(':');
    if (colon == std::string::npos) throw bad();
    const int channels = std::atoi(spec.substr(0, colon).c_str());
    std::vector<int> widths, kernels, strides;
    std::stringstream layers(spec.substr(colon + 1));
    for (std::string layer; std::getline(layers, layer, ',');) {
      int w = 0, k = 0, st = 1;
      if (std::sscanf(layer.c_str(), "%dx%d/%d", &w, &k, &st) < 2 || w <= 0 || k <= 0 || st <= 0) throw bad();
      if (w > 1024 || k > 64 || st > 64) throw PriorError("image branch '" + spec + "': a layer beyond 1024 channels, kernel 64 or stride 64");
      widths.push_back(w);
      kernels.push_back(k);
      strides.push_back(st);
    }
    if (channels <= 0 || channels > 16 || widths.empty() || widths.size() > 16) throw bad();
    AddBranch(first_channel, channels, widths, kernels, strides);
    return channels;
  }
  void AddBranch(int first_channel, int channels, const std::vector<int>& widths, const std::vector<int>& kernels,
                 const std::vector<int>& strides) {
    nn::Sequential s;
    int in = channels;
    for (std::size_t k = 0; k < widths.size(); ++k) {
      s->push_back(nn::Conv2d(nn::Conv2dOptions(in, widths[k], kernels[k]).stride(strides[k])));
      if (k + 1 < widths.size()) s->push_back(nn::ReLU());
      in = widths[k];
    }
    // The first branch keeps the name "convs" (checkpoints of one-branch nets).
    branches.push_back({first_channel, channels, register_module(branches.empty() ? "convs" : "convs" + std::to_string(branches.size()), s)});
    features += 2 * in;
  }
  torch::Tensor forward(const torch::Tensor& x) {
    if (branches.size() == 1) return SpatialSoftmax(branches[0].convs->forward(x));
    std::vector<torch::Tensor> parts;
    for (auto& b : branches) parts.push_back(SpatialSoftmax(b.convs->forward(x.narrow(1, b.first_channel, b.channels))));
    return torch::cat(parts, 1);
  }
  struct Branch {
    int first_channel = 0, channels = 1;
    nn::Sequential convs{nullptr};
  };
  std::vector<Branch> branches;
  int features = 0;
};
TORCH_MODULE(ImageNet);

nn::Sequential Mlp(int in, const std::vector<int>& hidden, int out) {
  nn::Sequential s;
  int prev = in;
  for (const int h : hidden) {
    s->push_back(nn::Linear(prev, h));
    s->push_back(nn::ReLU());
    prev = h;
  }
  s->push_back(nn::Linear(prev, out));
  return s;
}

struct CvaeImpl : nn::Module {
  explicit CvaeImpl(const PriorArch& a) : arch(a) {
    enc_image = register_module("enc_image", ImageNet(a));
    dec_image = register_module("dec_image", ImageNet(a));
    const int f = enc_image->features;
    const int step_in = f + a.state_dim + a.net_action_dim;
    enc_step = register_module("enc_step", Mlp(step_in, {128}, 128));
    if (a.sequence) enc_lstm = register_module("enc_lstm", nn::LSTM(nn::LSTMOptions(128, 128).batch_first(true)));
    enc_out = register_module("enc_out", nn::Linear(128, 2 * a.latent_dim));
    decoder = register_module("decoder", Mlp(f + a.state_dim + a.latent_dim, a.decoder_hidden, a.net_action_dim));
  }

  // images [B, T, C, H, W], state [B, T, d], actions [B, T, A], lengths [B] -> mu, logvar [B, latent].
  std::pair<torch::Tensor, torch::Tensor> Encode(const torch::Tensor& images, const torch::Tensor& state,
                                                 const torch::Tensor& actions, const torch::Tensor& lengths) {
    const auto b = images.size(0), t = images.size(1);
    torch::Tensor feat = enc_image->forward(images.flatten(0, 1)).reshape({b, t, -1});
    std::vector<torch::Tensor> parts{feat};
    if (arch.state_dim > 0) parts.push_back(state);
    parts.push_back(actions);
    torch::Tensor h = torch::relu(enc_step->forward(torch::cat(parts, 2)));  // [B, T, 128]
    if (arch.sequence) {
      const torch::Tensor out = std::get<0>(enc_lstm->forward(h));     // [B, T, 128]
      const torch::Tensor last = (lengths - 1).clamp_min(0).view({b, 1, 1}).expand({b, 1, out.size(2)});
      h = out.gather(1, last).squeeze(1);
    } else {
      h = h.select(1, 0);
    }
    const torch::Tensor o = enc_out->forward(h);
    return {o.narrow(1, 0, arch.latent_dim), o.narrow(1, arch.latent_dim, arch.latent_dim)};
  }

  // images [N, C, H, W], state [N, d], z [N, latent] -> [N, net_action_dim].
  torch::Tensor Decode(const torch::Tensor& images, const torch::Tensor& state, const torch::Tensor& z) {
    return DecodeFeatures(dec_image->forward(images), state, z);
  }
  // The part of the decoder after the image network: features [N, f] (the
  // image network's, one row per latent), state, z -> [N, net_action_dim].
  torch::Tensor DecodeFeatures(const torch::Tensor& features, const torch::Tensor& state, const torch::Tensor& z) {
    std::vector<torch::Tensor> parts{features};
    if (arch.state_dim > 0) parts.push_back(state);
    parts.push_back(z);
    return decoder->forward(torch::cat(parts, 1));
  }

  PriorArch arch;
  ImageNet enc_image{nullptr}, dec_image{nullptr};
  nn::Sequential enc_step{nullptr}, decoder{nullptr};
  nn::LSTM enc_lstm{nullptr};
  nn::Linear enc_out{nullptr};
};
TORCH_MODULE(Cvae);

// ---------- data ----------

// How observations and actions are scaled for the networks (stored in the checkpoint).
struct Normalisation {
  double depth_mean = 0.0, depth_std = 1.0;
  std::vector<double> state_mean, state_std, action_mean, action_std;  // action: the scaled parts
  nlohmann::json ToJson() const {
    return {{"depth_mean", depth_mean}, {"depth_std", depth_std}, {"state_mean", state_mean}, {"state_std", state_std},
            {"action_mean", action_mean}, {"action_std", action_std}};
  }
  static Normalisation FromJson(const nlohmann::json& j) {
    Normalisation n;
    n.depth_mean = j.at("depth_mean").get<double>();
    n.depth_std = j.at("depth_std").get<double>();
    n.state_mean = j.at("state_mean").get<std::vector<double>>();
    n.state_std = j.at("state_std").get<std::vector<double>>();
    n.action_mean = j.at("action_mean").get<std::vector<double>>();
    n.action_std = j.at("action_std").get<std::vector<double>>();
    return n;
  }
};

// The image the networks see: depth (normalised) then RGB (scaled), box-filtered to arch.image_size.
void FillImage(const PriorArch& a, const Normalisation& n, const DepthImage* depth, const RgbImage* rgb, float* out) {
  const int s = a.image_size;
  // Each channel is normalised into a plane of doubles first (the same
  // expressions as always, so the same values: an RGB byte's through a table
  // of its 256), then box-filtered in the order it always was: the same
  // floats to the bit, in two thirds of the time.
  thread_local std::vector<double> plane;
  const auto fill = [&](int w, int h, int channels, auto normalise) {
    if (w != h || w % s != 0) {
      throw PriorError("a " + std::to_string(w) + " x " + std::to_string(h) + " image does not box-filter to the " + a.task +
                       " networks' " + std::to_string(s) + " x " + std::to_string(s));
    }
    const int f = w / s;  // integer downsampling factor
    plane.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
    for (int c = 0; c < channels; ++c) {
      normalise(c, plane.data());
      const double* p = plane.data();
      for (int v = 0; v < s; ++v) {
        for (int u = 0; u < s; ++u) {
          double acc = 0.0;
          for (int dv = 0; dv < f; ++dv) {
            const double* row = p + static_cast<std::size_t>(v * f + dv) * static_cast<std::size_t>(w) + static_cast<std::size_t>(u * f);
            for (int du = 0; du < f; ++du) acc += row[du];
          }
          *out++ = static_cast<float>(acc / (f * f));
        }
      }
    }
  };
  if (depth != nullptr) {
    fill(depth->width, depth->height, 1, [&](int, double* p) {
      const float* d = depth->data.data();
      for (std::size_t i = 0; i < depth->data.size(); ++i) p[i] = (d[i] - n.depth_mean) / n.depth_std;
    });
  }
  if (rgb != nullptr) {
    static const std::array<double, 256> kByte = [] {
      std::array<double, 256> t{};
      for (int b = 0; b < 256; ++b) t[static_cast<std::size_t>(b)] = (b / 255.0 - 0.5) / 0.25;
      return t;
    }();
    fill(rgb->width, rgb->height, 3, [&](int c, double* p) {
      const unsigned char* b = rgb->data.data() + c;
      const std::size_t pixels = rgb->data.size() / 3;
      for (std::size_t i = 0; i < pixels; ++i) p[i] = kByte[b[i * 3]];
    });
  }
}

// The environment's action as the network's target (arch.coding).
std::vector<float> NetAction(const PriorArch& a, const Normalisation& n, const Eigen::VectorXf& action) {
  const ActionCoding& c = a.coding;
  if (c.categorical > 0) {
    Eigen::Index best = 0;
    action.maxCoeff(&best);
    std::vector<float> one_hot(static_cast<std::size_t>(c.categorical), 0.0f);
    one_hot[static_cast<std::size_t>(best)] = 1.0f;
    return one_hot;
  }
  std::vector<float> out;
  for (int k = 0; k < c.scaled; ++k) out.push_back(static_cast<float>((action[k] - n.action_mean[static_cast<std::size_t>(k)]) / n.action_std[static_cast<std::size_t>(k)]));
  if (c.half_turn_yaw) {
    // The gripper is symmetric under a half turn: twice the yaw is continuous.
    out.push_back(std::sin(2.0f * action[c.scaled]));
    out.push_back(std::cos(2.0f * action[c.scaled]));
  }
  return out;
}

Eigen::VectorXd EnvAction(const PriorArch& a, const Normalisation& n, const float* net) {
  const ActionCoding& c = a.coding;
  if (c.categorical > 0) {
    Eigen::VectorXd s(c.categorical);
    for (int k = 0; k < c.categorical; ++k) s[k] = net[k];
    return s;
  }
  Eigen::VectorXd out(c.env_dim());
  for (int k = 0; k < c.scaled; ++k) out[k] = net[k] * n.action_std[static_cast<std::size_t>(k)] + n.action_mean[static_cast<std::size_t>(k)];
  if (c.half_turn_yaw) out[c.scaled] = 0.5 * std::atan2(net[c.scaled], net[c.scaled + 1]);
  return out;
}

// Grasp's rotation augmentation. The task camera looks straight down its axis
// with the principal point at the image centre, image right along world -y and
// image down along -x; so turning the scene by theta (counter-clockwise seen
// from above) about the axis moves pixel (u, v), taken from the centre, to
// (u cos + v sin, -u sin + v cos). images [N, C, H, W] (square), theta [N].
torch::Tensor RotateImages(const torch::Tensor& images, const torch::Tensor& theta) {
  namespace F = torch::nn::functional;
  const torch::Tensor c = torch::cos(theta), s = torch::sin(theta), zero = torch::zeros_like(theta);
  // The grid says where each output pixel samples the input: the inverse turn. The
  // border's replicas are the table (depth along the axis is flat).
  const torch::Tensor inverse = torch::stack({torch::stack({c, -s, zero}, 1), torch::stack({s, c, zero}, 1)}, 1);  // [N, 2, 3]
  const torch::Tensor grid = F::affine_grid(inverse, images.sizes(), /*align_corners=*/true);
  return F::grid_sample(images, grid, F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kBorder).align_corners(true));
}

// The grasp network's targets [N, 5] (scaled x, y, z; sin 2 yaw, cos 2 yaw) of the same scene turned by theta [N].
torch::Tensor RotateGraspActions(const Normalisation& n, const torch::Tensor& a, const torch::Tensor& theta) {
  const torch::Tensor x = a.select(1, 0) * n.action_std[0] + (n.action_mean[0] - kTaskCameraAxisX);
  const torch::Tensor y = a.select(1, 1) * n.action_std[1] + (n.action_mean[1] - kTaskCameraAxisY);
  const torch::Tensor c = torch::cos(theta), s = torch::sin(theta), c2 = torch::cos(2 * theta), s2 = torch::sin(2 * theta);
  const torch::Tensor sin2 = a.select(1, 3), cos2 = a.select(1, 4);
  return torch::stack({(c * x - s * y + (kTaskCameraAxisX - n.action_mean[0])) / n.action_std[0],
                       (s * x + c * y + (kTaskCameraAxisY - n.action_mean[1])) / n.action_std[1], a.select(1, 2),
                       sin2 * c2 + cos2 * s2, cos2 * c2 - sin2 * s2},
                      1);
}

// Every step of the demos as flat tensors, and the items (runs of steps) the encoder sees.
struct StepData {
  torch::Tensor images, state, actions;  // [S, C, H, W], [S, d], [S, A]
  struct Item {
    std::int64_t first = 0, length = 1;
  };
  std::vector<Item> items;
  std::size_t steps() const { return static_cast<std::size_t>(images.size(0)); }
};

StepData BuildSteps(const PriorArch& a, const Normalisation& n, const std::vector<DemoRecord>& demos) {
  std::size_t total = 0;
  for (const auto& d : demos) total += static_cast<std::size_t>(d.num_samples());
  const int s = a.image_size, c = a.image_channels;
  StepData out;
  out.images = torch::empty({static_cast<std::int64_t>(total), c, s, s});
  out.state = torch::zeros({static_cast<std::int64_t>(total), std::max(1, a.state_dim)});
  out.actions = torch::empty({static_cast<std::int64_t>(total), a.net_action_dim});
  float* img = out.images.data_ptr<float>();
  float* st = out.state.data_ptr<float>();
  float* act = out.actions.data_ptr<float>();
  std::int64_t k = 0;
  for (const auto& d : demos) {
    const std::int64_t first = k;
    for (int t = 0; t < d.num_samples(); ++t, ++k) {
      const auto ut = static_cast<std::size_t>(t);
      FillImage(a, n, ut < d.depth.size() ? &d.depth[ut] : nullptr, a.image_channels == 4 && ut < d.rgb.size() ? &d.rgb[ut] : nullptr,
                img + k * c * s * s);
      for (int j = 0; j < a.state_dim; ++j) {
        st[k * std::max(1, a.state_dim) + j] = static_cast<float>((d.obs_state[ut][j] - n.state_mean[static_cast<std::size_t>(j)]) / n.state_std[static_cast<std::size_t>(j)]);
      }
      const auto na = NetAction(a, n, d.actions[ut]);
      std::copy(na.begin(), na.end(), act + k * a.net_action_dim);
    }
    const std::int64_t len = k - first;
    if (a.window == 0) {
      out.items.push_back({first, len});
    } else {
      for (std::int64_t t = 0; t + a.window <= len || t == 0; ++t) out.items.push_back({first + t, std::min<std::int64_t>(a.window, len - t)});
    }
  }
  return out;
}

Normalisation Measure(const PriorArch& a, const std::vector<DemoRecord>& demos) {
  Normalisation n;
  double sum = 0, sq = 0, count = 0;
  for (const auto& d : demos) {
    for (const auto& img : d.depth) {
      for (const float v : img.data) {
        sum += v;
        sq += static_cast<double>(v) * v;
        count += 1;
      }
    }
  }
  if (count > 0) {
    n.depth_mean = sum / count;
    n.depth_std = std::max(1e-3, std::sqrt(std::max(0.0, sq / count - n.depth_mean * n.depth_mean)));
  }
  const auto moments = [](const std::vector<std::vector<double>>& rows, std::size_t dims, std::vector<double>& mean, std::vector<double>& stdev) {
    mean.assign(dims, 0.0);
    stdev.assign(dims, 1.0);
    if (rows.empty()) return;
    for (const auto& r : rows) {
      for (std::size_t j = 0; j < dims; ++j) mean[j] += r[j] / static_cast<double>(rows.size());
    }
    for (std::size_t j = 0; j < dims; ++j) {
      double v = 0;
      for (const auto& r : rows) v += (r[j] - mean[j]) * (r[j] - mean[j]) / static_cast<double>(rows.size());
      stdev[j] = std::max(1e-4, std::sqrt(v));
    }
  };
  std::vector<std::vector<double>> states, actions;
  for (const auto& d : demos) {
    for (int t = 0; t < d.num_samples(); ++t) {
      const auto ut = static_cast<std::size_t>(t);
      if (a.state_dim > 0) states.emplace_back(d.obs_state[ut].data(), d.obs_state[ut].data() + a.state_dim);
      actions.emplace_back(d.actions[ut].data(), d.actions[ut].data() + d.actions[ut].size());
    }
  }
  moments(states, static_cast<std::size_t>(a.state_dim), n.state_mean, n.state_std);
  moments(actions, static_cast<std::size_t>(a.coding.scaled), n.action_mean, n.action_std);
  return n;
}

// A batch of items padded to the longest: images [B, T, C, H, W], state, actions, lengths, mask [B, T].
struct Batch {
  torch::Tensor images, state, actions, lengths, mask;
};

Batch MakeBatch(const StepData& data, const std::vector<std::int64_t>& item_ids) {
  const auto b = static_cast<std::int64_t>(item_ids.size());
  std::int64_t t_max = 1;
  for (const auto i : item_ids) t_max = std::max(t_max, data.items[static_cast<std::size_t>(i)].length);
  std::vector<std::int64_t> index(static_cast<std::size_t>(b * t_max)), lengths(static_cast<std::size_t>(b));
  std::vector<float> mask(static_cast<std::size_t>(b * t_max), 0.0f);
  for (std::int64_t r = 0; r < b; ++r) {
    const auto& it = data.items[static_cast<std::size_t>(item_ids[static_cast<std::size_t>(r)])];
    lengths[static_cast<std::size_t>(r)] = it.length;
    for (std::int64_t t = 0; t < t_max; ++t) {
      const bool valid = t < it.length;
      index[static_cast<std::size_t>(r * t_max + t)] = it.first + (valid ? t : 0);
      mask[static_cast<std::size_t>(r * t_max + t)] = valid ? 1.0f : 0.0f;
    }
  }
  const torch::Tensor idx = torch::tensor(index, torch::kLong);
  Batch out;
  const auto shape = [&](const torch::Tensor& x) {
    std::vector<std::int64_t> s{b, t_max};
    for (std::int64_t d = 1; d < x.dim(); ++d) s.push_back(x.size(d));
    return s;
  };
  out.images = data.images.index_select(0, idx).reshape(shape(data.images));
  out.state = data.state.index_select(0, idx).reshape(shape(data.state));
  out.actions = data.actions.index_select(0, idx).reshape(shape(data.actions));
  out.lengths = torch::tensor(lengths, torch::kLong);
  out.mask = torch::tensor(mask).reshape({b, t_max});
  return out;
}

// The weight w of "l1+<w>l2" (grasp's 0.1, push's 3); -1 when the loss is not of that form.
double StepLossL2Weight(const std::string& loss) {
  if (loss.size() < 6 || loss.rfind("l1+", 0) != 0 || loss.substr(loss.size() - 2) != "l2") return -1.0;
  const std::string w = loss.substr(3, loss.size() - 5);
  char* end = nullptr;
  const double v = std::strtod(w.c_str(), &end);
  return end == w.c_str() + w.size() && std::isfinite(v) && v >= 0.0 ? v : -1.0;
}

// Reconstruction loss per step [N] (docs/LEARNING.md): L1 + w L2 of the action, or cross-entropy of the primitive.
torch::Tensor StepLoss(const PriorArch& a, const torch::Tensor& pred, const torch::Tensor& target) {
  if (a.loss == "cross-entropy") return -(torch::log_softmax(pred, 1) * target).sum(1);
  const double w = StepLossL2Weight(a.loss);
  const torch::Tensor d = pred - target;
  return d.abs().sum(1) + w * (d.pow(2).sum(1) + 1e-12).sqrt();
}

struct Losses {
  torch::Tensor rec, kl;  // sums over the batch: reconstruction per step, KL per item
  double steps = 0;
};

Losses Forward(Cvae& model, const Batch& b, bool sample) {
  const auto [mu, logvar] = model->Encode(b.images, b.state, b.actions, b.lengths);
  const torch::Tensor z0 = sample ? mu + torch::exp(0.5 * logvar) * torch::randn_like(mu) : mu;
  const auto bs = b.images.size(0), t = b.images.size(1);
  const torch::Tensor z = z0.unsqueeze(1).expand({bs, t, z0.size(1)}).flatten(0, 1);
  const torch::Tensor pred = model->Decode(b.images.flatten(0, 1), b.state.flatten(0, 1), z);
  const torch::Tensor mask = b.mask.flatten();
  Losses l;
  l.rec = (StepLoss(model->arch, pred, b.actions.flatten(0, 1)) * mask).sum();
  l.kl = (-0.5 * (1 + logvar - mu.pow(2) - logvar.exp()).sum(1)).sum();
  l.steps = mask.sum().item<double>();
  return l;
}

std::vector<EpochStats> HistoryFromJson(const nlohmann::json& history) {
  std::vector<EpochStats> h;
  for (const auto& e : history) {
    h.push_back({e.at("epoch").get<int>(), e.at("reconstruction").get<double>(), e.at("kl").get<double>(),
                 e.at("valid_reconstruction").get<double>(), e.at("samples_per_second").get<double>(), e.at("seconds").get<double>()});
  }
  return h;
}

}  // namespace

// ---------- architecture ----------

nlohmann::json PriorArch::ToJson() const {
  return {{"task", task}, {"latent_dim", latent_dim}, {"image_size", image_size}, {"image_channels", image_channels},
          {"state_dim", state_dim}, {"action_dim", action_dim}, {"net_action_dim", net_action_dim},
          {"sequence", sequence}, {"window", window}, {"loss", loss}, {"image_branches", image_branches},
          {"decoder_hidden", decoder_hidden}};
}

PriorArch PriorArch::FromJson(const nlohmann::json& j) {
  PriorArch a;
  a.task = j.at("task").get<std::string>();
  a.latent_dim = j.at("latent_dim").get<int>();
  a.image_size = j.at("image_size").get<int>();
  a.image_channels = j.at("image_channels").get<int>();
  a.state_dim = j.at("state_dim").get<int>();
  a.action_dim = j.at("action_dim").get<int>();
  a.net_action_dim = j.at("net_action_dim").get<int>();
  a.sequence = j.at("sequence").get<bool>();
  a.window = j.at("window").get<int>();
  a.loss = j.at("loss").get<std::string>();
  a.image_branches = j.at("image_branches").get<std::vector<std::string>>();
  a.decoder_hidden = j.at("decoder_hidden").get<std::vector<int>>();
  // The numbers size the networks before any weight is read: a file that
  // claims a latent of 10^7 would allocate gigabytes. Our architectures use a
  // small fraction of each limit.
  const auto within = [](const char* name, long long v, long long lo, long long hi) {
    if (v < lo || v > hi) {
      throw PriorError(std::string("arch.") + name + " = " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
  };
  within("latent_dim", a.latent_dim, 1, 1024);
  within("image_size", a.image_size, 0, 1024);
  within("image_channels", a.image_channels, 0, 16);
  within("state_dim", a.state_dim, 0, 4096);
  within("action_dim", a.action_dim, 1, 64);
  within("net_action_dim", a.net_action_dim, 1, 64);
  within("window", a.window, 0, 64);
  within("image_branches (count)", static_cast<long long>(a.image_branches.size()), 0, 8);
  for (const auto& b : a.image_branches) within("image_branches (characters)", static_cast<long long>(b.size()), 1, 256);
  within("decoder_hidden (layers)", static_cast<long long>(a.decoder_hidden.size()), 0, 16);
  for (const int w : a.decoder_hidden) within("decoder_hidden (width)", w, 1, 8192);
  try {
    a.coding = MakeTask(a.task)->action_coding();
  } catch (const UsageError& e) {
    throw PriorError(std::string("arch.task: ") + e.what());
  }
  if (a.coding.categorical > 0 ? a.loss != "cross-entropy" : StepLossL2Weight(a.loss) < 0.0) {
    throw PriorError("arch.loss '" + a.loss + "' is not " + (a.coding.categorical > 0 ? "cross-entropy" : "of the form l1+<w>l2") +
                     ", the " + a.task + " task's kind of loss");
  }
  // The actions' widths are the coding's: a file that says otherwise would
  // have the decoder's output read past its end.
  if (a.action_dim != a.coding.env_dim() || a.net_action_dim != a.coding.net_dim()) {
    throw PriorError("arch.action_dim " + std::to_string(a.action_dim) + " and net_action_dim " + std::to_string(a.net_action_dim) +
                     " are not the " + a.task + " task's " + std::to_string(a.coding.env_dim()) + " and " + std::to_string(a.coding.net_dim()));
  }
  return a;
}

void RequireDeployable(const PriorArch& prior, const std::string& task) {
  if (task == prior.task) return;
  const PriorArch deployed = PriorArchFor(task);  // names an unknown task
  std::vector<std::string> differ;
  const auto same = [&](const char* what, long long a, long long b) {
    if (a != b) differ.push_back(std::string(what) + " " + std::to_string(b) + ", not " + std::to_string(a));
  };
  same("image size", prior.image_size, deployed.image_size);
  same("image channels", prior.image_channels, deployed.image_channels);
  same("state dimensions", prior.state_dim, deployed.state_dim);
  same("action dimensions", prior.action_dim, deployed.action_dim);
  same("network action dimensions", prior.net_action_dim, deployed.net_action_dim);
  same("encoder window", prior.window, deployed.window);
  const ActionCoding &a = prior.coding, &b = MakeTask(task)->action_coding();
  if (a.categorical != b.categorical || a.scaled != b.scaled || a.half_turn_yaw != b.half_turn_yaw) differ.push_back("another action coding");
  if (ObservationCameraJson(*MakeTask(prior.task)) != ObservationCameraJson(*MakeTask(task))) differ.push_back("another observation camera");
  if (differ.empty()) return;
  std::string why;
  for (const auto& d : differ) why += (why.empty() ? "" : ", ") + d;
  throw PriorError("a " + prior.task + " prior cannot run on " + task + ": its observations or actions differ (" + task + " has " + why + ")");
}

PriorArch PriorArchFor(const std::string& task) {
  std::unique_ptr<Task> t;
  try {
    t = MakeTask(task);
  } catch (const UsageError& e) {
    throw PriorError("no prior architecture for task '" + task + "': " + e.what());
  }
  nlohmann::json j = PriorArch().ToJson();  // the defaults, for what the task leaves out
  j.update(t->prior_architecture());
  j["task"] = task;
  return PriorArch::FromJson(j);
}

nlohmann::json PriorTrainingConfig::ToJson() const {
  return {{"epochs", epochs}, {"batch_size", batch_size}, {"learning_rate", learning_rate}, {"weight_decay", weight_decay},
          {"final_lr_fraction", final_lr_fraction},
          {"kl_weight", kl_weight}, {"kl_anneal_epochs", kl_anneal_epochs}, {"seed", seed}, {"valid_fraction", valid_fraction},
          {"threads", threads}, {"rotate_augment", rotate_augment}};
}

// ---------- trainer ----------

struct PriorTrainer::Impl {
  PriorArch arch;
  PriorTrainingConfig config;
  std::filesystem::path out;
  Normalisation norm;
  StepData train, valid;
  Cvae model{nullptr};
  std::unique_ptr<torch::optim::AdamW> optimizer;
  int epoch = 0;
  std::vector<EpochStats> history;
  nlohmann::json dataset_info;
  nlohmann::json fine_tuned_from;  // null: trained from scratch

  // A checkpoint is three files, committed together: each is written whole
  // as NAME.next (prior.json.next last, naming the weights' hashes), then the
  // three are renamed into place. A kill before prior.json.next is whole
  // leaves the old checkpoint (and .next files CompleteCheckpoint removes);
  // a kill between the renames leaves prior.json.next, from which
  // CompleteCheckpoint finishes the commit.
  void Save() {
    std::filesystem::create_directories(out);
    WriteFileAtomically(out / "prior.pt.next", [&](const std::filesystem::path& p) { torch::save(model, p.string()); });
    WriteFileAtomically(out / "optimizer.pt.next", [&](const std::filesystem::path& p) { torch::save(*optimizer, p.string()); });
    nlohmann::json h = nlohmann::json::array();
    for (const auto& e : history) {
      h.push_back({{"epoch", e.epoch}, {"reconstruction", e.reconstruction}, {"kl", e.kl},
                   {"valid_reconstruction", e.valid_reconstruction}, {"samples_per_second", e.samples_per_second}, {"seconds", e.seconds}});
    }
    nlohmann::json meta{{"format", kFormat}, {"arch", arch.ToJson()}, {"config", config.ToJson()},
                        {"normalisation", norm.ToJson()}, {"dataset", dataset_info}, {"epochs_done", epoch}, {"history", h},
                        {"weights", {{"prior.pt", HashHex(HashFile(out / "prior.pt.next"))},
                                     {"optimizer.pt", HashHex(HashFile(out / "optimizer.pt.next"))}}}};
    if (!fine_tuned_from.is_null()) meta["fine_tuned_from"] = fine_tuned_from;
    // The metadata last: a checkpoint counts once its JSON says so.
    WriteJsonAtomically(out / "prior.json.next", meta);
    for (const char* f : {"prior.pt", "optimizer.pt", "prior.json"}) {
      MaybeKillBeforeRename(out / f);  // the kill tests' fault between the renames
      std::filesystem::rename(out / (std::string(f) + ".next"), out / f);
    }
    FsyncPath(out);
  }
};

namespace {

// The writer's repair of a checkpoint a kill cut short (see Impl::Save):
// with prior.json.next whole, the commit is finished; without it, the
// .next files of an unfinished one are removed. Then the weights must be
// the ones prior.json names.
void CompleteCheckpoint(const std::filesystem::path& dir) {
  const auto next = [&](const char* f) { return dir / (std::string(f) + ".next"); };
  if (std::filesystem::exists(next("prior.json"))) {
    for (const char* f : {"prior.pt", "optimizer.pt", "prior.json"}) {
      if (std::filesystem::exists(next(f))) std::filesystem::rename(next(f), dir / f);
    }
    FsyncPath(dir);
    LogWarning("prior: " + dir.string() + ": the last checkpoint was cut between its files; its commit is finished now");
  } else {
    for (const char* f : {"prior.pt", "optimizer.pt"}) std::filesystem::remove(next(f));
  }
}

// A prior.json, parsed and of our format; `what` names it in the error
// ("checkpoint", "prior to fine-tune").
nlohmann::json ReadPriorMeta(const std::filesystem::path& file, const std::string& what) {
  nlohmann::json meta;
  try {
    std::ifstream(file) >> meta;
  } catch (const std::exception& e) {
    throw PriorError(what + " " + file.string() + ": not JSON (" + e.what() + ")");
  }
  if (meta.value("format", std::string()) != kFormat) throw PriorError(what + " " + file.string() + " is not a pacstudio prior");
  return meta;
}

// Whether prior.pt and optimizer.pt are the files `meta` names (checkpoints
// from before it named them: yes); else what differs.
std::string WeightsMismatch(const std::filesystem::path& dir, const nlohmann::json& meta, bool with_optimizer) {
  if (!meta.contains("weights")) return "";
  for (const char* f : {"prior.pt", "optimizer.pt"}) {
    if (!with_optimizer && std::string(f) == "optimizer.pt") continue;
    const std::string now = HashHex(HashFile(dir / f));
    if (now != meta["weights"].value(f, std::string())) {
      return (dir / f).string() + " is not the file prior.json names (" + now + ", not " + meta["weights"].value(f, std::string()) +
             "): a checkpoint cut between its files, or a file replaced";
    }
  }
  return "";
}

}  // namespace

PriorTrainer::PriorTrainer(const DemoSet& demos, const std::filesystem::path& out_dir, const PriorTrainingConfig& config)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  CompleteCheckpoint(out_dir);
  // Every core; a fixed count, so that a resumed run adds up as an uninterrupted one did.
  torch::set_num_threads(config.threads > 0 ? config.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
  m.config = config;
  m.out = out_dir;
  const std::string task = demos.task();
  if (demos.train.empty()) throw PriorError("dataset " + demos.name + " has no demos to train on");
  m.arch = PriorArchFor(task);
  const std::string camera = ObservationCameraMismatch(*MakeTask(task), demos.env_args.value("observation_camera", nlohmann::json()));
  if (!camera.empty()) throw PriorError("dataset " + demos.name + ": its demos were " + camera + ": record them again");
  m.config.rotate_augment = config.rotate_augment && MakeTask(task)->rotation_symmetric();
  for (const auto& d : demos.train) {
    if ((m.arch.image_channels >= 1 && d.depth.size() != static_cast<std::size_t>(d.num_samples())) ||
        (m.arch.state_dim > 0 && (d.obs_state.empty() || d.obs_state[0].size() != m.arch.state_dim))) {
      throw PriorError("dataset " + demos.name + ": " + d.env.task + " demo without the observations a " + task + " prior needs");
    }
  }
  m.dataset_info = demos.source;
  m.dataset_info["task"] = task;
  m.dataset_info["observation_camera"] = ObservationCameraJson(*MakeTask(task));
  m.dataset_info["task_config"] = TaskOptionsJson(TaskOptionsFromJson(demos.env_args.value("task_config", nlohmann::json::object())));

  // The prior to fine-tune, where one is named: its networks must be this
  // task's. Its task may be another of the same networks (a push-easy prior
  // fine-tuned on push-hard corrections: demonstrations from another
  // region than deployment's); the result is this task's prior.
  nlohmann::json from_meta;
  if (!config.init_from.empty()) {
    const auto from_file = config.init_from / "prior.json";
    if (!std::ifstream(from_file)) throw PriorError("prior to fine-tune " + from_file.string() + ": cannot be read (train one with 'pacstudio train-prior')");
    from_meta = ReadPriorMeta(from_file, "prior to fine-tune");
    const auto networks = [](nlohmann::json arch) {
      if (arch.is_object()) arch.erase("task");
      return arch;
    };
    if (networks(from_meta.value("arch", nlohmann::json())) != networks(m.arch.ToJson())) {
      throw PriorError("prior to fine-tune " + from_file.string() + " is not of the " + task + " architecture the dataset " + demos.name +
                       " needs (" + from_meta.value("arch", nlohmann::json()).dump() + ")");
    }
    const std::string torn = WeightsMismatch(config.init_from, from_meta, false);
    if (!torn.empty()) throw PriorError("prior to fine-tune " + from_file.string() + ": " + torn);
    m.fine_tuned_from = {{"path", std::filesystem::absolute(config.init_from).string()},
                         {"prior.pt", HashHex(HashFile(config.init_from / "prior.pt"))},
                         {"epochs_done", from_meta.value("epochs_done", 0)},
                         {"task", from_meta.value("arch", nlohmann::json::object()).value("task", std::string())},
                         {"dataset_hash", from_meta.value("dataset", nlohmann::json::object()).value("hash", nlohmann::json())}};
  }
  const auto meta_file = out_dir / "prior.json";
  nlohmann::json meta;
  if (std::filesystem::exists(meta_file)) {
    meta = ReadPriorMeta(meta_file, "checkpoint");
    if (meta.value("arch", nlohmann::json()) != m.arch.ToJson()) {
      throw UsageError("checkpoint " + meta_file.string() + " is of another architecture (" + meta["arch"].dump() + ")");
    }
    if (meta.at("dataset").at("hash") != m.dataset_info["hash"]) {
      throw UsageError("checkpoint " + meta_file.string() + " was trained on another dataset (" +
                       meta.at("dataset").value("path", std::string("demos given in memory")) +
                       " as it was then): use another --out folder");
    }
    if (meta.at("dataset").value("corrections", nlohmann::json()) != m.dataset_info.value("corrections", nlohmann::json())) {
      throw UsageError("checkpoint " + meta_file.string() + " was trained with another choice of corrections (" +
                       meta.at("dataset").value("corrections", nlohmann::json()).dump() + "): pass the same --corrections, or use another --out folder");
    }
    const nlohmann::json was = meta.value("fine_tuned_from", nlohmann::json());
    const auto same_start = [](const nlohmann::json& a, const nlohmann::json& b) {
      return a.is_null() == b.is_null() && (a.is_null() || a.value("prior.pt", std::string()) == b.value("prior.pt", std::string()));
    };
    if (!same_start(was, m.fine_tuned_from)) {
      throw UsageError("checkpoint " + meta_file.string() + (was.is_null() ? " was trained from scratch" : " was fine-tuned from " + was.value("path", std::string()) + " as its weights were then") +
                       (m.fine_tuned_from.is_null() ? "" : ", not from " + m.fine_tuned_from.value("path", std::string())) +
                       ": resume it as it began, or use another --out folder");
    }
    m.norm = Normalisation::FromJson(meta.at("normalisation"));
  } else if (!from_meta.is_null()) {
    m.norm = Normalisation::FromJson(from_meta.at("normalisation"));  // the coding the weights were trained with
  } else {
    m.norm = Measure(m.arch, demos.train);
  }
  m.train = BuildSteps(m.arch, m.norm, demos.train);
  m.valid = BuildSteps(m.arch, m.norm, demos.valid);
  torch::manual_seed(DeriveSeed(config.seed, 0, HashString("prior-init")));
  m.model = Cvae(m.arch);
  m.optimizer = std::make_unique<torch::optim::AdamW>(
      m.model->parameters(), torch::optim::AdamWOptions(config.learning_rate).weight_decay(config.weight_decay));
  if (meta.is_null() && !config.init_from.empty()) {
    try {
      torch::load(m.model, (config.init_from / "prior.pt").string());
    } catch (const std::exception& e) {
      throw PriorError("prior to fine-tune " + (config.init_from / "prior.pt").string() + " does not load: " + e.what());
    }
    LogInfo("prior: fine-tuning " + config.init_from.string() + " (after its " + std::to_string(from_meta.value("epochs_done", 0)) + " epochs) into " + out_dir.string());
  }
  if (!meta.is_null()) {
    const std::string torn = WeightsMismatch(out_dir, meta, true);
    if (!torn.empty()) throw PriorError("checkpoint " + meta_file.string() + ": " + torn + "; resuming would train another model: use another --out folder");
    try {
      torch::load(m.model, (out_dir / "prior.pt").string());
      torch::load(*m.optimizer, (out_dir / "optimizer.pt").string());
    } catch (const std::exception& e) {
      throw PriorError("checkpoint " + (out_dir / "prior.pt").string() + " does not load: " + e.what());
    }
    m.epoch = meta.at("epochs_done").get<int>();
    m.history = HistoryFromJson(meta.at("history"));
    LogInfo("prior: resuming " + out_dir.string() + " after epoch " + std::to_string(m.epoch));
  }
}

namespace {
// `read` applied to a checkpoint's prior.json; a file that does not parse, or
// lacks what `read` looks up, is a PriorError naming it.
template <typename F>
auto FromPriorJson(const std::filesystem::path& file, F read) {
  try {
    nlohmann::json meta;
    std::ifstream(file) >> meta;
    return read(meta);
  } catch (const nlohmann::json::exception& e) {
    throw PriorError("checkpoint " + file.string() + " does not parse: " + e.what());
  }
}

TaskOptions TaskOptionsOfMeta(const nlohmann::json& meta) {
  return TaskOptionsFromJson(meta.at("dataset").value("task_config", nlohmann::json::object()));
}
}  // namespace

std::vector<EpochStats> ReadPriorHistory(const std::filesystem::path& dir) {
  const auto file = dir / "prior.json";
  if (!std::filesystem::exists(file)) return {};
  return FromPriorJson(file, [](const nlohmann::json& meta) { return HistoryFromJson(meta.at("history")); });
}

TaskOptions ReadPriorTaskOptions(const std::filesystem::path& dir) {
  const auto file = dir / "prior.json";
  if (!std::ifstream(file)) throw PriorError("checkpoint " + file.string() + ": cannot be read (train one with 'pacstudio train-prior')");
  return FromPriorJson(file, TaskOptionsOfMeta);
}

PriorTrainer::~PriorTrainer() = default;
const PriorArch& PriorTrainer::arch() const { return impl_->arch; }
int PriorTrainer::epoch() const { return impl_->epoch; }
int PriorTrainer::epochs() const { return impl_->config.epochs; }
std::size_t PriorTrainer::train_samples() const { return impl_->train.steps(); }
std::size_t PriorTrainer::valid_samples() const { return impl_->valid.steps(); }
const std::vector<EpochStats>& PriorTrainer::history() const { return impl_->history; }

bool PriorTrainer::RunEpoch(const std::atomic<bool>* cancel) {
  Impl& m = *impl_;
  if (done()) return true;
  const auto t0 = std::chrono::steady_clock::now();
  // This epoch's randomness (order, the reparameterisation's noise) comes from the seed and the epoch alone.
  torch::manual_seed(DeriveSeed(m.config.seed, static_cast<std::uint64_t>(m.epoch + 1), HashString("prior-epoch")));
  const double lambda = m.config.kl_anneal_epochs > 0
                            ? m.config.kl_weight * std::min(1.0, static_cast<double>(m.epoch + 1) / m.config.kl_anneal_epochs)
                            : m.config.kl_weight;
  // The learning rate of this epoch (a function of the epoch alone, so a resumed job matches).
  const double progress = m.config.epochs > 1 ? static_cast<double>(m.epoch) / (m.config.epochs - 1) : 0.0;
  const double lr = m.config.learning_rate *
                    (m.config.final_lr_fraction + (1.0 - m.config.final_lr_fraction) * 0.5 * (1.0 + std::cos(M_PI * progress)));
  for (auto& group : m.optimizer->param_groups()) static_cast<torch::optim::AdamWOptions&>(group.options()).lr(lr);
  const torch::Tensor order = torch::randperm(static_cast<std::int64_t>(m.train.items.size()), torch::kLong);
  const auto* ord = order.data_ptr<std::int64_t>();
  m.model->train();
  double rec = 0, kl = 0, steps = 0, items = 0;
  for (std::size_t s = 0; s < m.train.items.size(); s += static_cast<std::size_t>(m.config.batch_size)) {
    if (cancel != nullptr && cancel->load()) return false;
    std::vector<std::int64_t> ids(ord + s, ord + std::min(m.train.items.size(), s + static_cast<std::size_t>(m.config.batch_size)));
    Batch b = MakeBatch(m.train, ids);
    if (m.config.rotate_augment) {  // grasp: one step per item; a fresh angle per sample, from this epoch's seed
      const torch::Tensor theta = (torch::rand({b.images.size(0)}, torch::kDouble) * 2.0 - 1.0).mul(M_PI).to(torch::kFloat);
      b.images = RotateImages(b.images.flatten(0, 1), theta).reshape(b.images.sizes());
      b.actions = RotateGraspActions(m.norm, b.actions.flatten(0, 1), theta).reshape(b.actions.sizes());
    }
    const Losses l = Forward(m.model, b, true);
    const torch::Tensor loss = (l.rec + lambda * l.kl) / static_cast<double>(ids.size());
    m.optimizer->zero_grad();
    loss.backward();
    m.optimizer->step();
    rec += l.rec.item<double>();
    kl += l.kl.item<double>();
    steps += l.steps;
    items += static_cast<double>(ids.size());
  }
  // Validation: z the encoder's mean.
  m.model->eval();
  double vrec = 0, vsteps = 0;
  {
    torch::NoGradGuard no_grad;
    for (std::size_t s = 0; s < m.valid.items.size(); s += static_cast<std::size_t>(m.config.batch_size)) {
      std::vector<std::int64_t> ids;
      for (std::size_t i = s; i < std::min(m.valid.items.size(), s + static_cast<std::size_t>(m.config.batch_size)); ++i) ids.push_back(static_cast<std::int64_t>(i));
      const Losses l = Forward(m.model, MakeBatch(m.valid, ids), false);
      vrec += l.rec.item<double>();
      vsteps += l.steps;
    }
  }
  ++m.epoch;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.history.push_back({m.epoch, rec / std::max(1.0, steps), kl / std::max(1.0, items), vrec / std::max(1.0, vsteps), steps / seconds, seconds});
  m.Save();
  return true;
}

// ---------- policy ----------

void RotateGraspExample(DepthImage& depth, Eigen::VectorXd& action, double theta) {
  if (depth.width != depth.height || action.size() != 4) throw std::invalid_argument("RotateGraspExample: a square depth image and a grasp (x, y, z, yaw)");
  const PriorArch arch = PriorArchFor("grasp");
  Normalisation n;
  n.action_mean = {0.0, 0.0, 0.0};
  n.action_std = {1.0, 1.0, 1.0};
  const torch::Tensor angle = torch::full({1}, theta, torch::kFloat);
  const torch::Tensor img = torch::from_blob(depth.data.data(), {1, 1, depth.height, depth.width}, torch::kFloat);
  const torch::Tensor turned = RotateImages(img, angle).contiguous();
  std::copy_n(turned.data_ptr<float>(), depth.data.size(), depth.data.begin());
  const std::vector<float> net = NetAction(arch, n, action.cast<float>());
  const torch::Tensor a = RotateGraspActions(n, torch::tensor(net).reshape({1, 5}), angle).contiguous();
  action = EnvAction(arch, n, a.data_ptr<float>());
}

void SetTorchThreads(int threads) { torch::set_num_threads(std::max(1, threads)); }

Eigen::VectorXd EpisodeLatent(std::uint64_t seed, std::int64_t index, int dim) {
  Rng rng(DeriveSeed(seed, static_cast<std::uint64_t>(index), HashString("prior-z")));
  Eigen::VectorXd z(dim);
  for (Eigen::Index k = 0; k < z.size(); ++k) z[k] = rng.Normal();
  return z;
}

struct PriorPolicy::Impl {
  PriorArch arch;
  Normalisation norm;
  nlohmann::json meta;
  mutable Cvae model{nullptr};
};

PriorPolicy PriorTrainer::policy() const {
  auto impl = std::make_unique<PriorPolicy::Impl>();
  impl->arch = impl_->arch;
  impl->norm = impl_->norm;
  impl->model = Cvae(impl_->arch);
  // A copy of the weights through the checkpoint's own serialisation.
  std::stringstream buf;
  torch::save(impl_->model, buf);
  torch::load(impl->model, buf);
  impl->model->eval();
  return PriorPolicy(std::move(impl));
}

PriorPolicy::PriorPolicy(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PriorPolicy::PriorPolicy(PriorPolicy&&) noexcept = default;
PriorPolicy& PriorPolicy::operator=(PriorPolicy&&) noexcept = default;
PriorPolicy::~PriorPolicy() = default;
const PriorArch& PriorPolicy::arch() const { return impl_->arch; }
const nlohmann::json& PriorPolicy::metadata() const { return impl_->meta; }

TaskOptions PriorPolicy::task_options() const { return TaskOptionsOfMeta(impl_->meta); }

std::int64_t PriorPolicy::decoder_parameters() const {
  std::int64_t n = 0;
  for (const auto& p : impl_->model->dec_image->parameters()) n += p.numel();
  for (const auto& p : impl_->model->decoder->parameters()) n += p.numel();
  return n;
}

PriorPolicy PriorPolicy::Load(const std::filesystem::path& dir) {
  auto impl = std::make_unique<Impl>();
  const auto meta_file = dir / "prior.json";
  // The weights' bytes, read once and checked against the hash prior.json
  // names before they are loaded: a trainer may be committing a newer
  // checkpoint meanwhile (then a moment later both agree again).
  std::string weights;
  for (int attempt = 0;; ++attempt) {
    std::ifstream in(meta_file);
    if (!in) throw PriorError("checkpoint " + meta_file.string() + ": cannot be read (train one with 'pacstudio train-prior')");
    try {
      in >> impl->meta;
      if (impl->meta.value("format", std::string()) != kFormat) throw std::runtime_error("not a pacstudio prior");
      impl->arch = PriorArch::FromJson(impl->meta.at("arch"));
      impl->norm = Normalisation::FromJson(impl->meta.at("normalisation"));
    } catch (const std::exception& e) {
      throw PriorError("checkpoint " + meta_file.string() + ": " + e.what());
    }
    std::ifstream w(dir / "prior.pt", std::ios::binary);
    weights.assign(std::istreambuf_iterator<char>(w), std::istreambuf_iterator<char>());
    const std::string named = impl->meta.contains("weights") ? impl->meta["weights"].value("prior.pt", std::string()) : "";
    const std::string now = HashHex(Fnv1a().Add(weights.data(), weights.size()).value());
    if (named.empty() || named == now) break;
    if (attempt == 40) {
      throw PriorError("checkpoint " + (dir / "prior.pt").string() + " is not the file prior.json names (" + now + ", not " + named +
                       "): a checkpoint cut between its files, or a file replaced; the same train-prior command repairs a cut one");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const std::string camera =
      ObservationCameraMismatch(*MakeTask(impl->arch.task), impl->meta.at("dataset").value("observation_camera", nlohmann::json()));
  if (!camera.empty()) throw PriorError("checkpoint " + meta_file.string() + ": its demos were " + camera + ": train it again on demos recorded now");
  impl->model = Cvae(impl->arch);
  try {
    std::istringstream bytes(weights);
    torch::load(impl->model, bytes);
  } catch (const std::exception& e) {
    throw PriorError("checkpoint " + (dir / "prior.pt").string() + " does not hold the weights of the " + impl->arch.task +
                     " architecture its JSON names: " + std::string(e.what()).substr(0, 200));
  }
  impl->model->eval();
  return PriorPolicy(std::move(impl));
}

namespace {

// Whether two observations are the same to the bit (images and state).
bool SameObservation(const Observation& a, const Observation& b) {
  return a.depth.width == b.depth.width && a.depth.height == b.depth.height && a.depth.data == b.depth.data && a.rgb.width == b.rgb.width &&
         a.rgb.height == b.rgb.height && a.rgb.data == b.rgb.data && a.state.size() == b.state.size() && a.state == b.state;
}

// A hash of every 61st value of the images and of all of the state (FNV-1a
// over their bits): only a first sieve, since SameObservation compares every
// bit of the ones it matches, and hashing whole images cost more than the
// decoder's per-observation work it saves.
std::size_t ObservationHash(const Observation& o) {
  std::uint64_t h = 1469598103934665603ull;
  const auto mix = [&h](std::uint64_t bits) { h = (h ^ bits) * 1099511628211ull; };
  mix(o.depth.data.size());
  mix(o.rgb.data.size());
  for (std::size_t i = 0; i < o.depth.data.size(); i += 61) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &o.depth.data[i], sizeof bits);
    mix(bits);
  }
  for (std::size_t i = 0; i < o.rgb.data.size(); i += 61) mix(o.rgb.data[i]);
  for (Eigen::Index i = 0; i < o.state.size(); ++i) {
    std::uint64_t bits = 0;
    std::memcpy(&bits, &o.state[i], sizeof bits);
    mix(bits);
  }
  return static_cast<std::size_t>(h);
}

}  // namespace

std::vector<Eigen::VectorXd> PriorPolicy::ActBatch(const std::vector<const Observation*>& obs, const std::vector<Eigen::VectorXd>& zs) const {
  const PriorArch& a = impl_->arch;
  if (obs.size() != zs.size()) throw std::invalid_argument("ActBatch: " + std::to_string(obs.size()) + " observations, " + std::to_string(zs.size()) + " latents");
  const auto n = static_cast<std::int64_t>(obs.size());
  if (n == 0) return {};
  // The image networks see each distinct observation once: the latents that
  // share one (grasp's samples of one environment, NES's antithetic pair at
  // the start) share its features.
  std::vector<std::int64_t> row_of(static_cast<std::size_t>(n));
  std::vector<const Observation*> distinct;
  std::unordered_multimap<std::size_t, std::int64_t> seen;
  for (std::int64_t i = 0; i < n; ++i) {
    const Observation& o = *obs[static_cast<std::size_t>(i)];
    const std::size_t h = ObservationHash(o);
    std::int64_t found = -1;
    for (auto [it, end] = seen.equal_range(h); it != end && found < 0; ++it) {
      if (SameObservation(*distinct[static_cast<std::size_t>(it->second)], o)) found = it->second;
    }
    if (found < 0) {
      found = static_cast<std::int64_t>(distinct.size());
      distinct.push_back(&o);
      seen.emplace(h, found);
    }
    row_of[static_cast<std::size_t>(i)] = found;
  }
  // PyTorch runs a small convolution on a batch of one by its own kernel and
  // on larger batches by oneDNN's, and the two round differently (nav's
  // third convolution, 32 x 23 x 23 in: scores differ by up to 3e-8). A
  // batch of one is decoded as a batch of two, itself twice, so that every
  // decision goes through oneDNN and does not depend on the batch it is
  // decoded in, nor on which other latents share its observation
  // (PriorTest.BatchedDecodingEqualsOneAtATimeBitForBit).
  const auto u = static_cast<std::int64_t>(distinct.size()), u_run = std::max<std::int64_t>(2, u), n_run = std::max<std::int64_t>(2, n);
  const std::int64_t pixels = static_cast<std::int64_t>(a.image_channels) * a.image_size * a.image_size;
  torch::Tensor images = torch::empty({u_run, a.image_channels, a.image_size, a.image_size});
  for (std::int64_t k = 0; k < u_run; ++k) {
    const Observation& o = *distinct[static_cast<std::size_t>(std::min(k, u - 1))];
    FillImage(a, impl_->norm, o.depth.width > 0 ? &o.depth : nullptr, a.image_channels == 4 ? &o.rgb : nullptr, images.data_ptr<float>() + k * pixels);
  }
  torch::Tensor state = torch::zeros({n_run, std::max(1, a.state_dim)});
  torch::Tensor z = torch::empty({n_run, a.latent_dim});
  std::vector<std::int64_t> rows(static_cast<std::size_t>(n_run));
  for (std::int64_t i = 0; i < n_run; ++i) {
    const std::int64_t src = std::min(i, n - 1);
    const Observation& o = *obs[static_cast<std::size_t>(src)];
    rows[static_cast<std::size_t>(i)] = row_of[static_cast<std::size_t>(src)];
    if (a.state_dim > 0 && o.state.size() != a.state_dim) {
      throw std::invalid_argument("an observation's state has " + std::to_string(o.state.size()) + " numbers, the prior's " + std::to_string(a.state_dim));
    }
    for (int j = 0; j < a.state_dim; ++j) {
      state[i][j] = static_cast<float>((o.state[j] - impl_->norm.state_mean[static_cast<std::size_t>(j)]) / impl_->norm.state_std[static_cast<std::size_t>(j)]);
    }
    const Eigen::VectorXd& zi = zs[static_cast<std::size_t>(src)];
    if (zi.size() != a.latent_dim) throw std::invalid_argument("z has " + std::to_string(zi.size()) + " dimensions, the prior " + std::to_string(a.latent_dim));
    for (int j = 0; j < a.latent_dim; ++j) z[i][j] = static_cast<float>(zi[j]);
  }
  torch::NoGradGuard no_grad;
  const torch::Tensor features = impl_->model->dec_image->forward(images).index_select(0, torch::tensor(rows, torch::kLong));
  const torch::Tensor out = impl_->model->DecodeFeatures(features, state, z).contiguous();
  std::vector<Eigen::VectorXd> actions;
  for (std::int64_t i = 0; i < n; ++i) actions.push_back(EnvAction(a, impl_->norm, out.data_ptr<float>() + i * a.net_action_dim));
  return actions;
}

Eigen::VectorXd PriorPolicy::Act(const Observation& o, const Eigen::VectorXd& z) const { return ActBatch({&o}, {z}).front(); }

void PriorPolicy::ExportTorchScript(const std::filesystem::path& file, const Eigen::VectorXd& mu, const Eigen::VectorXd& log_var) const {
  const PriorArch& a = impl_->arch;
  const Normalisation& n = impl_->norm;
  if (mu.size() != a.latent_dim || log_var.size() != a.latent_dim) {
    throw PriorError("a posterior of " + std::to_string(mu.size()) + " dimensions for a prior of " + std::to_string(a.latent_dim));
  }
  torch::jit::Module m("pacstudio_policy");
  const auto doubles = [](const std::vector<double>& v) {
    return v.empty() ? torch::zeros({0}, torch::kFloat64) : torch::tensor(v, torch::kFloat64);
  };
  const auto eigen = [](const Eigen::VectorXd& v) { return torch::tensor(std::vector<double>(v.data(), v.data() + v.size()), torch::kFloat64); };
  m.register_attribute("task", c10::StringType::get(), a.task);
  m.register_attribute("latent_dim", c10::IntType::get(), static_cast<std::int64_t>(a.latent_dim));
  m.register_attribute("depth_mean", c10::FloatType::get(), n.depth_mean);
  m.register_attribute("depth_std", c10::FloatType::get(), n.depth_std);
  m.register_buffer("state_mean", doubles(n.state_mean));
  m.register_buffer("state_std", doubles(n.state_std));
  m.register_buffer("action_mean", doubles(n.action_mean));
  m.register_buffer("action_std", doubles(n.action_std));
  m.register_buffer("mu", eigen(mu));
  m.register_buffer("log_var", eigen(log_var));
  // The code is written out layer by layer, each layer's weights registered
  // beside it: the same operations, in the same order, as Decode.
  int param = 0;
  const auto weights = [&](const torch::Tensor& w, const torch::Tensor& b) {
    const std::string name = "p" + std::to_string(param++);
    m.register_parameter(name + "_w", w.detach().clone(), false);
    m.register_parameter(name + "_b", b.detach().clone(), false);
    return name;
  };
  std::ostringstream src;
  src << "def spatial_softmax(self, x: Tensor) -> Tensor:\n"
         "    n, c, h, w = x.size(0), x.size(1), x.size(2), x.size(3)\n"
         "    p = torch.softmax(x.reshape(n, c, h * w), -1).reshape(n, c, h, w)\n"
         "    xs = torch.linspace(-1.0, 1.0, w)\n"
         "    ys = torch.linspace(-1.0, 1.0, h)\n"
         "    return torch.cat([(p.sum(2) * xs).sum(-1), (p.sum(3) * ys).sum(-1)], 1)\n\n";
  // The image as FillImage makes it: normalised in double, box-filtered to the networks' size, then float.
  const int s = a.image_size;
  src << "def image(self, observation: Dict[str, Tensor]) -> Tensor:\n    parts: List[Tensor] = []\n";
  const auto box = [&](const std::string& var, int channels) {
    src << "    f = " << var << ".size(1) // " << s << "\n"
        << "    " << var << " = " << var << ".reshape(" << channels << ", " << s << ", f, " << s << ", f).sum(4).sum(2) / (f * f)\n"
        << "    parts.append(" << var << ".float())\n";
  };
  if (a.image_channels == 1 || a.image_channels == 4) {
    src << "    d = (observation['depth'].double() - self.depth_mean) / self.depth_std\n";
    box("d", 1);
  }
  if (a.image_channels == 4) {
    src << "    r = (observation['rgb'].double().permute(2, 0, 1) / 255.0 - 0.5) / 0.25\n";
    box("r", 3);
  }
  src << "    return torch.cat(parts, 0).unsqueeze(0)\n\n";
  // The decoder's image branches, each convolutions then a spatial softmax.
  src << "def forward(self, observation: Dict[str, Tensor], z: Tensor) -> Tensor:\n    x = self.image(observation)\n    feats: List[Tensor] = []\n";
  for (const auto& b : impl_->model->dec_image->branches) {
    src << "    h = x.narrow(1, " << b.first_channel << ", " << b.channels << ")\n";
    for (const auto& child : b.convs->children()) {
      if (const auto* conv = child->as<nn::Conv2dImpl>()) {
        const std::string w = weights(conv->weight, conv->bias);
        const auto stride = (*conv->options.stride())[0];
        src << "    h = torch.conv2d(h, self." << w << "_w, self." << w << "_b, [" << stride << ", " << stride << "])\n";
      } else if (child->as<nn::ReLUImpl>() != nullptr) {
        src << "    h = torch.relu(h)\n";
      } else {
        throw PriorError("export: the image branch holds a layer TorchScript export does not know");
      }
    }
    src << "    feats.append(self.spatial_softmax(h))\n";
  }
  if (a.state_dim > 0) src << "    feats.append(((observation['state'].double().reshape(1, -1) - self.state_mean) / self.state_std).float())\n";
  src << "    feats.append(z.reshape(1, -1).float())\n    h = torch.cat(feats, 1)\n";
  for (const auto& child : impl_->model->decoder->children()) {
    if (const auto* lin = child->as<nn::LinearImpl>()) {
      const std::string w = weights(lin->weight, lin->bias);
      src << "    h = torch.linear(h, self." << w << "_w, self." << w << "_b)\n";
    } else if (child->as<nn::ReLUImpl>() != nullptr) {
      src << "    h = torch.relu(h)\n";
    } else {
      throw PriorError("export: the decoder holds a layer TorchScript export does not know");
    }
  }
  // The action as EnvAction codes it, in double.
  src << "    o = h[0].double()\n";
  const ActionCoding& c = a.coding;
  if (c.categorical > 0) {
    src << "    return o\n";
  } else {
    src << "    scaled = o.narrow(0, 0, " << c.scaled << ") * self.action_std + self.action_mean\n";
    if (c.half_turn_yaw) {
      src << "    return torch.cat([scaled, (0.5 * torch.atan2(o[" << c.scaled << "], o[" << c.scaled + 1 << "])).reshape(1)], 0)\n";
    } else {
      src << "    return scaled\n";
    }
  }
  src << "\ndef sample_z(self, eps: Tensor) -> Tensor:\n    return self.mu + torch.exp(0.5 * self.log_var) * eps.double()\n";
  try {
    m.define(src.str());
    m.save(file.string());
  } catch (const std::exception& e) {
    throw PriorError("export to " + file.string() + " failed: " + std::string(e.what()).substr(0, 400));
  }
}

}  // namespace pac
