// The scaled BSSRDF (oss/models.h): Jensen's dipole with the scaled light
// distance, its exact mode in blocks of points (BssrdfBlock).
#include "kernels.h"
#include "oss/model_info.h"

namespace oss {
namespace {

using namespace models_detail;

// The scaled dipole over blocks of points, structure of arrays, so that the
// compiler vectorises the square roots and divisions and exp_in_place()
// takes the six exponentials of a point (two sources, three channels) in
// vectors. The same arithmetic, in the same order, as R_d_channel() and
// S_d() (oss/dipole.h); the constants of a material are hoisted here.
struct BssrdfBlock {
  DipoleConstants c;
  double k;
  FresnelMode mode;
  double eta2;  // eta * eta (fresnel_dielectric's)
  double f0;    // Schlick's f0
  double z_r[3], z_v[3], zr2[3], zv2[3], s_tr[3], a4pi[3];

  BssrdfBlock(const DipoleConstants& dc, double k_, FresnelMode m) noexcept : c(dc), k(k_), mode(m) {
    eta2 = c.eta * c.eta;
    f0 = ((c.eta - 1.0) / (c.eta + 1.0)) * ((c.eta - 1.0) / (c.eta + 1.0));
    for (int j = 0; j < 3; ++j) {
      z_r[j] = c.z_r[j];
      z_v[j] = c.z_v[j];
      zr2[j] = c.z_r[j] * c.z_r[j];
      zv2[j] = c.z_v[j] * c.z_v[j];
      s_tr[j] = c.sigma_tr[j];
      a4pi[j] = c.alpha[j] / (4.0 * kPi);
    }
  }

  // fresnel_transmittance(cos_i, eta, Mode), written without branches.
  template <FresnelMode Mode>
  double ft(double cos_i) const noexcept {
    const double ci = std::clamp(cos_i, 0.0, 1.0);
    if constexpr (Mode == FresnelMode::schlick) {
      const double m = 1.0 - ci;
      return 1.0 - (f0 + (1.0 - f0) * (m * m) * (m * m) * m);
    }
    const double eta = c.eta;
    const double sin2_t = (1.0 - ci * ci) / eta2;
    // Total internal reflection (sin2_t >= 1, eta < 1 only) reflects all;
    // the max() only keeps that lane's unused square root quiet.
    const double cos_t = std::sqrt(std::max(1.0 - sin2_t, 0.0));
    const double r_s = (ci - eta * cos_t) / (ci + eta * cos_t);
    const double r_p = (eta * ci - cos_t) / (eta * ci + cos_t);
    const double fr = 0.5 * (r_s * r_s + r_p * r_p);
    return 1.0 - (sin2_t >= 1.0 ? 1.0 : fr);
  }

  // The lanes that for_each_block runs it at (vector_exp.h).
  static int width() noexcept { return wide_block_width(); }

  // The block's code for W lanes (run_lanes, vector_exp.h).
  template <int W>
  [[gnu::always_inline]] void lanes(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
                                    double (*out)[kBlock]) const noexcept {
    if (mode == FresnelMode::schlick)
      run<FresnelMode::schlick, W>(b, begin, m, light, out);
    else
      run<FresnelMode::exact, W>(b, begin, m, light, out);
  }

  template <FresnelMode Mode, int W>
  [[gnu::always_inline]] void run(const ShadingBatch& b, std::size_t begin, std::size_t m, const PointLight& light,
                                  double (*out)[kBlock]) const noexcept {
    alignas(32) double in[12][kBlock];
    // Whole vectors: the lanes past m repeat the first point, and are dropped.
    const std::size_t me = (m + W - 1) / W * W;
    for (std::size_t i = 0; i < me; ++i) {
      const std::size_t j = begin + (i < m ? i : 0);
      put3(in, 0, i, b.P[j]), put3(in, 3, i, b.N[j]), put3(in, 6, i, b.V[j]);
    }
    alignas(32) double r[kBlock], pre[kBlock];
    const double lx = light.position.x, ly = light.position.y, lz = light.position.z;
#pragma omp simd
    for (std::size_t i = 0; i < me; ++i) {
      const auto [nx, ny, nz, vx, vy, vz, Lx, Ly, Lz, dist] = lane_geometry(in, 6, i, lx, ly, lz);
      // The scaled distance, mm; k = 0 gives r = 0 also for a light at infinity.
      const double kd = k * dist;
      r[i] = k > 0.0 ? kd : 0.0;
      const double cos_i = std::abs(dot3(nx, ny, nz, Lx, Ly, Lz));
      pre[i] = kInvPi * (ft<Mode>(cos_i) * ft<Mode>(dot3(nx, ny, nz, vx, vy, vz)));
    }
    // R_d_channel(): in[] is reused for 1/d_r, 1/d_v (rows 0-5); ex holds
    // the exponents, then the exponentials.
    alignas(32) double ex[6][kBlock], d[6][kBlock];
    for (int c3 = 0; c3 < 3; ++c3)
#pragma omp simd
      for (std::size_t i = 0; i < me; ++i) {
        const double ar = std::abs(r[i]);
        const double rr = ar < 1e100 ? ar : 1e100;
        const double r2 = rr * rr;
        const double dr2 = r2 + zr2[c3], dv2 = r2 + zv2[c3];
        const double inv_dr = 1.0 / std::sqrt(dr2), inv_dv = 1.0 / std::sqrt(dv2);
        const double d_r = dr2 * inv_dr, d_v = dv2 * inv_dv;
        in[2 * c3][i] = inv_dr, in[2 * c3 + 1][i] = inv_dv;
        d[2 * c3][i] = d_r, d[2 * c3 + 1][i] = d_v;
        ex[2 * c3][i] = -s_tr[c3] * d_r, ex[2 * c3 + 1][i] = -s_tr[c3] * d_v;
      }
    for (int q = 0; q < 6; ++q) exp_in_place<W>(ex[q], me);
    for (int c3 = 0; c3 < 3; ++c3) {
      const double lc = light.color[c3] * light.L;
#pragma omp simd
      for (std::size_t i = 0; i < me; ++i) {
        const double inv_dr = in[2 * c3][i], inv_dv = in[2 * c3 + 1][i];
        const double real = z_r[c3] * (s_tr[c3] * d[2 * c3][i] + 1.0) * ex[2 * c3][i] * (inv_dr * inv_dr * inv_dr);
        const double virt =
            z_v[c3] * (s_tr[c3] * d[2 * c3 + 1][i] + 1.0) * ex[2 * c3 + 1][i] * (inv_dv * inv_dv * inv_dv);
        out[c3][i] = lc * (pre[i] * (a4pi[c3] * (real + virt)));
      }
    }
  }

  // One point, through the same block code.
  Vec3 point(const ShadingPoint& s, const PointLight& light) const noexcept {
    return block_point(*this, s, light, nullptr);
  }
};

}  // namespace

BssrdfModel::BssrdfModel(const Material& m) {
  validate(m);
  require_extinction(m);
  dipole_ = DipoleConstants::from(dipole_params(m));
  R_d_total_ = R_d_total(dipole_);
  k_ = m.k;
  mm_per_unit_ = m.mm_per_unit;
  fresnel_ = m.fresnel;
}

// The scalar and the batch entry points share BssrdfBlock (one point is a
// block of one), so the two give the same bits.
Vec3 BssrdfModel::radiance(const ShadingPoint& s, const PointLight& light) const noexcept {
  const BssrdfBlock block(dipole_, k_, fresnel_);
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) { return block.point(p, l); };
  return exact_radiance(s, light, kernel, linear_in_L(kernel));
}

void BssrdfModel::radiance(const ShadingBatch& b, const PointLight& light, Vec3OutView out) const noexcept {
  const BssrdfBlock block(dipole_, k_, fresnel_);
  const auto kernel = [&](const ShadingPoint& p, const PointLight& l) { return block.point(p, l); };
  for_each_block(b, light, out, block, kernel, linear_in_L(kernel));
}

void BssrdfModel::lit_factors(const ShadingPoint& s, Vec3& front, Vec3& back) const noexcept {
  const Vec3 N = safe_normalize(s.N, Vec3(0.0, 0.0, 1.0));
  const double NoV = glm::dot(N, safe_normalize(s.V, N));
  // Per point: the view-side Fresnel and the light-side mean 1 - Fdr.
  front = (1.0 - dipole_.Fdr) * fresnel_transmittance(NoV, dipole_.eta, fresnel_) * R_d_total_ * kInvPi;
  const double t_mm = s.thickness > 0.0 ? s.thickness * mm_per_unit_ : 0.0;
  back = front * R_d_falloff(dipole_, t_mm);
}

Vec3 BssrdfModel::radiance_lit(const ShadingPoint& s, const SceneLights& lights) const noexcept {
  Vec3 front, back;
  lit_factors(s, front, back);
  return light_loop(s, lights, [&](const Vec3&, const Vec3&, const Vec3&, double NoL) {
    return NoL > 0.0 ? NoL * front : -NoL * back;
  });
}

OSS_MODEL_BATCH_ENTRY_POINTS(BssrdfModel)

// The ambient entry: radiance_lit's front NoL+ + back (-NoL)+ with the
// cosine-weighted light replaced by E_front and E_back (oss/models.h).
Vec3 BssrdfModel::radiance_ambient(const ShadingPoint& s, const Vec3& E_front, const Vec3& E_back) const noexcept {
  return ambient_of(*this, s, E_front, E_back);
}

// The dipole's constants (paper eqs. 3 and 4); the scene-lit shader adds
// what its lit_factors read: Fdr, the total R_d and the profile at r = 0 for
// the falloff R_d(r)/R_d(0), in which alpha' cancels (R_d_falloff).
std::vector<DerivedConstant> BssrdfModel::shader_constants(Mode mode) const {
  const DipoleConstants& c = dipole_;
  std::vector<DerivedConstant> out = {
      {"alpha", 3, c.alpha, "", "reduced albedo alpha' = sigma_s'/sigma_t' (paper eq. 3)"},
      {"sigma_tr", 3, c.sigma_tr, "mm^-1", "effective transport coefficient sqrt(3 sigma_a sigma_t') (paper eq. 3)"},
      {"z_r", 3, c.z_r, "mm", "real source depth 1/sigma_t' (paper eq. 4)"},
      {"z_v", 3, c.z_v, "mm", "virtual source height z_r + 4 A D (paper eq. 4)"}};
  if (mode == Mode::scene) {
    DipoleConstants unit = c;
    unit.alpha = Vec3(1.0);
    out.push_back(
        {"Fdr_eta", 1, Vec3(c.Fdr, 0.0, 0.0), "", "diffuse Fresnel reflectance Fdr(eta) of the dipole (paper eq. 4)"});
    out.push_back({"R_d_total", 3, R_d_total_, "", "total diffuse reflectance R_d of the dipole (MODELS.md, Model 2)"});
    out.push_back({"R_d_0", 3, R_d(unit, 0.0), "mm^-2", "dipole profile R_d(r = 0) for alpha' = 1 (paper eq. 3)"});
  }
  return out;
}

// The registry's row (oss/model_info.h).
const ModelInfo& BssrdfModel::info() {
  static const ModelInfo row{
      Model::bssrdf, "bssrdf", "Scaled BSSRDF", "Jensen 2001 dipole with the scaled light distance",
      /*thickness_exact=*/false, /*thickness_scene=*/true, /*texture_input=*/false, /*menu_position=*/1,
      /*free_scene=*/{"mm_per_unit", "gain"}, /*free_exact=*/{"k", "gain"},
      /*glsl_exact=*/{"common.glsl", "dipole.glsl", "light.glsl", "node_bssrdf.glsl"},
      /*glsl_scene=*/{"common.glsl", "dipole.glsl", "scene_light.glsl", "node_bssrdf_lit.glsl", kLightLoopGlsl},
      // k scales the light distance of the exact mode; mm_per_unit, the thickness of the scene-lit one.
      /*reads_exact=*/{"sigma_a", "sigma_s", "eta", "k", "fresnel"},
      /*reads_scene=*/{"sigma_a", "sigma_s", "eta", "fresnel", "mm_per_unit"}};
  return row;
}

}  // namespace oss
