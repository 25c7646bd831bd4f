// Forward pass keeping the gates, backpropagation through time, and the
// backward of Gram-Schmidt and the clamped geodesic, one batch slice a thread.
#include "model/gru_grad.h"

// GCC 12 takes the deliberately undefined lanes in Eigen's AVX-512 transposes
// for uninitialised reads; the pragma must precede the intrinsics' headers.
#pragma GCC diagnostic ignored "-Wuninitialized"
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <functional>
#include <mutex>
#include <thread>

namespace wc {
namespace {

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using ConstMat = Eigen::Map<const RowMat>;
using MutMat = Eigen::Map<RowMat>;
using ConstRow = Eigen::Map<const Eigen::RowVectorXf>;
using MutRow = Eigen::Map<Eigen::RowVectorXf>;

// Runs fn(k) for k = 0..threads-1 on each Run(), k = 0 on the calling thread;
// the workers live as long as the pool and sleep between runs.
class Pool {
 public:
  Pool(int threads, std::function<void(int)> fn) : fn_(std::move(fn)) {
    for (int k = 1; k < threads; ++k) workers_.emplace_back([this, k] { Loop(k); });
  }
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    start_.notify_all();
    for (std::thread& w : workers_) w.join();
  }
  void Run() {
    if (workers_.empty()) {
      fn_(0);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mu_);
      pending_ = static_cast<int>(workers_.size());
      ++generation_;
    }
    start_.notify_all();
    fn_(0);
    std::unique_lock<std::mutex> lock(mu_);
    done_.wait(lock, [this] { return pending_ == 0; });
  }

 private:
  void Loop(int k) {
    uint64_t seen = 0;
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mu_);
        start_.wait(lock, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
      }
      fn_(k);
      std::lock_guard<std::mutex> lock(mu_);
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::function<void(int)> fn_;
  std::mutex mu_;
  std::condition_variable start_, done_;
  uint64_t generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::vector<std::thread> workers_;
};

// The clamped geodesic angle between RotationFrom6D(six) and the row-major
// rotation y; writes scale * d(angle)/d(six) into dsix. Mirrors torch: the
// normalisations divide by max(|v|, 1e-8), the clamp bounds are float and
// pass the gradient on their closed interval, acos' = -1/sqrt(1 - c^2).
double SampleLossAndGradient(const float* six, const float* y, double scale, float* dsix) {
  using V = Eigen::Vector3d;
  constexpr double kEps = 1e-8;
  const double lo = static_cast<float>(-1.0 + 1e-6), hi = static_cast<float>(1.0 - 1e-6);
  const V a(six[0], six[1], six[2]), b(six[3], six[4], six[5]);
  const double na = a.norm();
  const V c0 = a / std::max(na, kEps);
  const double d = c0.dot(b);
  const V u = b - d * c0;
  const double nu = u.norm();
  const V c1 = u / std::max(nu, kEps);
  const V c2 = c0.cross(c1);
  // sum(R * Y) with R = [c0 c1 c2] (columns) and Y(i, j) = y[3i + j].
  const V y0(y[0], y[3], y[6]), y1(y[1], y[4], y[7]), y2(y[2], y[5], y[8]);
  const double cosine = (c0.dot(y0) + c1.dot(y1) + c2.dot(y2) - 1.0) * 0.5;
  const double clamped = std::min(std::max(cosine, lo), hi);
  const double angle = std::acos(clamped);
  if (cosine < lo || cosine > hi) {
    std::fill(dsix, dsix + 6, 0.0f);
    return angle;
  }
  const double g = -scale * 0.5 / std::sqrt(1.0 - cosine * cosine);  // d/d trace
  V gc0 = g * y0, gc1 = g * y1;
  const V gc2 = g * y2;
  gc0 += c1.cross(gc2);
  gc1 += gc2.cross(c0);
  const V du = nu > kEps ? V((gc1 - c1 * c1.dot(gc1)) / nu) : V(gc1 / kEps);
  const double dd = -du.dot(c0);
  const V db = du + dd * c0;
  gc0 += dd * b - d * du;
  const V da = na > kEps ? V((gc0 - c0 * c0.dot(gc0)) / na) : V(gc0 / kEps);
  for (int i = 0; i < 3; ++i) {
    dsix[i] = static_cast<float>(da[i]);
    dsix[3 + i] = static_cast<float>(db[i]);
  }
  return angle;
}

}  // namespace

struct GruGradient::Impl {
  // One thread's batch slice and its buffers, grown on demand and reused, on
  // cache lines of its own. Sequences are time-major: row t * size + b is
  // step t of sample b.
  struct alignas(64) Slice {
    int size = 0, cap_rows = 0, cap_batch = 0;
    RowMat x0;                             // (W*bs) x D
    std::vector<RowMat> out, gates, hn;    // per layer: h_t, [r z n], W_hn h + b_hn
    RowMat gh;                             // bs x 3H
    RowMat six, dsix;                      // bs x 6
    RowMat dout, dbelow;                   // (W*bs) x H, d loss / d layer output
    RowMat carry, scratch;                 // bs x H
    std::vector<std::vector<float>> grad;  // per tensor; slice 0 writes the caller's
    double loss_sum = 0;
  };

  Impl(int input_dim, int hidden, int layers, int threads)
      : D(input_dim),
        H(hidden),
        L(layers),
        T(std::max(1, threads)),
        sizes(Sizes(input_dim, hidden, layers)),
        slices(T),
        targets(T, std::vector<float*>(sizes.size(), nullptr)),
        pool(T, [this](int k) { Work(k); }) {}

  static std::vector<int64_t> Sizes(int D, int H, int L) {
    std::vector<int64_t> s;
    for (int l = 0; l < L; ++l) {
      s.push_back(3 * H * (l == 0 ? D : H));
      s.push_back(3 * H * H);
      s.push_back(3 * H);
      s.push_back(3 * H);
    }
    s.push_back(6 * H);
    s.push_back(6);
    return s;
  }

  int InDim(int l) const { return l == 0 ? D : H; }
  ConstMat Wih(int l) const { return ConstMat((*params)[4 * l], 3 * H, InDim(l)); }
  ConstMat Whh(int l) const { return ConstMat((*params)[4 * l + 1], 3 * H, H); }
  ConstRow Bih(int l) const { return ConstRow((*params)[4 * l + 2], 3 * H); }
  ConstRow Bhh(int l) const { return ConstRow((*params)[4 * l + 3], 3 * H); }
  ConstMat HeadW() const { return ConstMat((*params)[4 * L], 6, H); }
  ConstRow HeadB() const { return ConstRow((*params)[4 * L + 1], 6); }

  void Reserve(Slice& s) {
    const int rows = W * s.size;
    if (rows > s.cap_rows) {
      s.x0.resize(rows, D);
      s.out.assign(L, RowMat(rows, H));
      s.gates.assign(L, RowMat(rows, 3 * H));
      s.hn.assign(L, RowMat(rows, H));
      s.dout.resize(rows, H);
      s.dbelow.resize(rows, H);
      s.cap_rows = rows;
    }
    if (s.size > s.cap_batch) {
      s.gh.resize(s.size, 3 * H);
      s.six.resize(s.size, 6);
      s.dsix.resize(s.size, 6);
      s.carry.resize(s.size, H);
      s.scratch.resize(s.size, H);
      s.cap_batch = s.size;
    }
  }

  void Work(int k) {
    Slice& s = slices[k];
    const int begin = static_cast<int>(static_cast<int64_t>(batch) * k / T);
    s.size = static_cast<int>(static_cast<int64_t>(batch) * (k + 1) / T) - begin;
    s.loss_sum = 0;
    std::vector<float*>& g = targets[k];
    if (k == 0) {
      g = *grads;
    } else {
      s.grad.resize(sizes.size());
      for (size_t i = 0; i < sizes.size(); ++i) {
        s.grad[i].resize(sizes[i]);
        g[i] = s.grad[i].data();
      }
    }
    if (s.size == 0) {
      for (size_t i = 0; i < sizes.size(); ++i) std::fill(g[i], g[i] + sizes[i], 0.0f);
      return;
    }
    Reserve(s);
    Forward(s, x + static_cast<int64_t>(begin) * W * D);
    Head(s, y + static_cast<int64_t>(begin) * 9);
    Backward(s, g);
  }

  void Forward(Slice& s, const float* xs) {
    const int bs = s.size, n = W * bs;
    for (int b = 0; b < bs; ++b)
      for (int t = 0; t < W; ++t)
        std::memcpy(s.x0.row(t * bs + b).data(), xs + (static_cast<int64_t>(b) * W + t) * D,
                    sizeof(float) * D);
    for (int l = 0; l < L; ++l) {
      const RowMat& in = l == 0 ? s.x0 : s.out[l - 1];
      auto G = s.gates[l].topRows(n);
      auto Hl = s.out[l].topRows(n);
      auto HN = s.hn[l].topRows(n);
      G.noalias() = in.topRows(n) * Wih(l).transpose();  // all steps at once
      G.rowwise() += Bih(l);
      auto gh = s.gh.topRows(bs);
      for (int t = 0; t < W; ++t) {
        if (t > 0) {
          gh.noalias() = Hl.middleRows((t - 1) * bs, bs) * Whh(l).transpose();
          gh.rowwise() += Bhh(l);
        } else {
          gh = Bhh(l).replicate(bs, 1);  // h_{-1} = 0
        }
        auto g = G.middleRows(t * bs, bs);
        auto r = g.leftCols(H);
        auto z = g.middleCols(H, H);
        auto c = g.rightCols(H);  // candidate n
        auto hn = HN.middleRows(t * bs, bs);
        auto h = Hl.middleRows(t * bs, bs);
        r.array() = (r.array() + gh.leftCols(H).array()).logistic();
        z.array() = (z.array() + gh.middleCols(H, H).array()).logistic();
        hn = gh.rightCols(H);
        c.array() = (c.array() + r.array() * hn.array()).tanh();
        if (t > 0)
          h.array() = c.array() + z.array() * (Hl.middleRows((t - 1) * bs, bs).array() - c.array());
        else
          h.array() = c.array() - z.array() * c.array();
      }
    }
  }

  void Head(Slice& s, const float* ys) {
    const int bs = s.size;
    auto six = s.six.topRows(bs);
    six.noalias() = s.out[L - 1].middleRows((W - 1) * bs, bs) * HeadW().transpose();
    six.rowwise() += HeadB();
    const double scale = 1.0 / batch;
    for (int b = 0; b < bs; ++b)
      s.loss_sum +=
          SampleLossAndGradient(s.six.row(b).data(), ys + 9 * b, scale, s.dsix.row(b).data());
  }

  void Backward(Slice& s, const std::vector<float*>& g) {
    const int bs = s.size, n = W * bs;
    auto dsix = s.dsix.topRows(bs);
    const auto hlast = s.out[L - 1].middleRows((W - 1) * bs, bs);
    MutMat(g[4 * L], 6, H).noalias() = dsix.transpose() * hlast;
    MutRow(g[4 * L + 1], 6) = dsix.colwise().sum();
    RowMat* dcur = &s.dout;
    RowMat* dnext = &s.dbelow;
    dcur->topRows(n - bs).setZero();
    dcur->middleRows(n - bs, bs).noalias() = dsix * HeadW();
    auto carry = s.carry.topRows(bs);
    auto A = s.scratch.topRows(bs);
    for (int l = L - 1; l >= 0; --l) {
      auto G = s.gates[l].topRows(n);
      auto HN = s.hn[l].topRows(n);
      auto Hl = s.out[l].topRows(n);
      auto dout = dcur->topRows(n);
      // Step t overwrites its [r z n] with d/d[a_r a_z (W_hn h + b_hn)] and
      // its hn with d/d a_n (a_* the gates' pre-activations), i.e. with the
      // gradients of [W_hh h + b_hh] and of the input projection's n part.
      for (int t = W - 1; t >= 0; --t) {
        auto dh = dout.middleRows(t * bs, bs);
        if (t < W - 1) dh += carry;
        auto gt = G.middleRows(t * bs, bs);
        auto r = gt.leftCols(H);
        auto z = gt.middleCols(H, H);
        auto c = gt.rightCols(H);
        auto hn = HN.middleRows(t * bs, bs);
        A.array() = dh.array() * (1.f - z.array()) * (1.f - c.array().square());
        if (t > 0) {
          carry.array() = dh.array() * z.array();
          z.array() = dh.array() * (Hl.middleRows((t - 1) * bs, bs).array() - c.array()) *
                      z.array() * (1.f - z.array());
        } else {
          z.array() = -dh.array() * c.array() * z.array() * (1.f - z.array());
        }
        c.array() = A.array() * r.array();
        r.array() = A.array() * hn.array() * r.array() * (1.f - r.array());
        hn = A;
        if (t > 0) carry.noalias() += gt * Whh(l);
      }
      const RowMat& in = l == 0 ? s.x0 : s.out[l - 1];
      const auto X = in.topRows(n);
      MutMat dwih(g[4 * l], 3 * H, InDim(l));
      MutMat dwhh(g[4 * l + 1], 3 * H, H);
      MutRow dbih(g[4 * l + 2], 3 * H);
      MutRow dbhh(g[4 * l + 3], 3 * H);
      dwih.topRows(2 * H).noalias() = G.leftCols(2 * H).transpose() * X;
      dwih.bottomRows(H).noalias() = HN.transpose() * X;
      if (W > 1)
        dwhh.noalias() = G.bottomRows(n - bs).transpose() * Hl.topRows(n - bs);
      else
        dwhh.setZero();
      dbih.head(2 * H) = G.leftCols(2 * H).colwise().sum();
      dbih.tail(H) = HN.colwise().sum();
      dbhh = G.colwise().sum();
      if (l > 0) {
        auto dx = dnext->topRows(n);
        dx.noalias() = G.leftCols(2 * H) * Wih(l).topRows(2 * H);
        dx.noalias() += HN * Wih(l).bottomRows(H);
        std::swap(dcur, dnext);
      }
    }
  }

  const int D, H, L, T;
  const std::vector<int64_t> sizes;  // floats per parameter tensor
  std::vector<Slice> slices;
  std::vector<std::vector<float*>> targets;
  // The current call's arguments, read by Work().
  const std::vector<const float*>* params = nullptr;
  const std::vector<float*>* grads = nullptr;
  const float* x = nullptr;
  const float* y = nullptr;
  int batch = 0, W = 0;
  Pool pool;  // last: its workers see the members above initialised
};

GruGradient::GruGradient(int input_dim, int hidden, int layers, int threads)
    : impl_(new Impl(input_dim, hidden, layers, threads)) {}

GruGradient::~GruGradient() = default;

std::vector<int64_t> GruGradient::ParameterSizes() const { return impl_->sizes; }

double GruGradient::LossAndGradient(const std::vector<const float*>& params, const float* x,
                                    const float* y, int batch, int window,
                                    const std::vector<float*>& grads) {
  Impl& m = *impl_;
  m.params = &params;
  m.grads = &grads;
  m.x = x;
  m.y = y;
  m.batch = batch;
  m.W = window;
  m.pool.Run();
  double loss = 0;
  const std::vector<int64_t>& sizes = m.sizes;
  for (int k = 0; k < m.T; ++k) {
    loss += m.slices[k].loss_sum;
    if (k == 0 || m.slices[k].size == 0) continue;
    for (size_t i = 0; i < sizes.size(); ++i)
      Eigen::Map<Eigen::VectorXf>(grads[i], sizes[i]) +=
          Eigen::Map<const Eigen::VectorXf>(m.targets[k][i], sizes[i]);
  }
  return batch > 0 ? loss / batch : 0.0;
}

}  // namespace wc
