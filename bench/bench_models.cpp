// Scalar and batch evaluation of each model (Google Benchmark). The numpy
// comparison is bench/compare_numpy.py, which times both in one process.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "oss/models.h"

namespace {

using oss::Vec3;

// n random shading points in structure-of-arrays layout, on a unit sphere
// lit from outside (the common case: a mix of lit and unlit points).
struct Points {
  explicit Points(std::size_t count)
      : n(count), P(3 * count), N(3 * count), T(3 * count), V(3 * count), out(3 * count) {
    std::mt19937_64 gen(1);
    std::normal_distribution<double> normal;
    auto unit = [&] { return glm::normalize(Vec3(normal(gen), normal(gen), normal(gen))); };
    for (std::size_t i = 0; i < n; ++i) {
      const Vec3 p = unit(), t = unit(), v = unit();
      for (int c = 0; c < 3; ++c) {
        P[c * n + i] = p[c];
        N[c * n + i] = p[c];
        T[c * n + i] = t[c];
        V[c * n + i] = v[c];
      }
    }
  }
  oss::Vec3View view(const std::vector<double>& a) const { return {a.data(), 1, static_cast<std::ptrdiff_t>(n)}; }
  oss::ShadingBatch batch() const { return {n, view(P), view(N), view(T), view(V)}; }
  oss::ShadingPoint point(std::size_t i) const {
    return {{P[i], P[n + i], P[2 * n + i]},
            {N[i], N[n + i], N[2 * n + i]},
            {T[i], T[n + i], T[2 * n + i]},
            {V[i], V[n + i], V[2 * n + i]}};
  }
  std::size_t n;
  std::vector<double> P, N, T, V, out;
};

const oss::PointLight kLight{{0.5, 1.5, 2.0}, Vec3(1.0), 2.0};

template <class Model>
void BM_Scalar(benchmark::State& state) {
  const Model model(oss::make_material("skin1"));
  const Points pts(1024);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(model.radiance(pts.point(i), kLight));
    i = (i + 1) & 1023;
  }
  state.SetItemsProcessed(state.iterations());
}

template <class Model>
void BM_Batch(benchmark::State& state) {
  const Model model(oss::make_material("skin1"));
  Points pts(static_cast<std::size_t>(state.range(0)));
  const oss::Vec3OutView out{pts.out.data(), 1, static_cast<std::ptrdiff_t>(pts.n)};
  for (auto _ : state) {
    model.radiance(pts.batch(), kLight, out);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

BENCHMARK(BM_Scalar<oss::BrdfModel>);
BENCHMARK(BM_Scalar<oss::BssrdfModel>);
BENCHMARK(BM_Scalar<oss::OssModel>);
BENCHMARK(BM_Batch<oss::BrdfModel>)->Arg(1 << 16)->Arg(1 << 20);
BENCHMARK(BM_Batch<oss::BssrdfModel>)->Arg(1 << 16)->Arg(1 << 20);
BENCHMARK(BM_Batch<oss::OssModel>)->Arg(1 << 16)->Arg(1 << 20);

}  // namespace
