// The free formulas of the core, with keyword arguments named as in MODELS.md
// and defaults and range checks taken from the parameter table.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "convert.h"
#include "oss/dipole.h"
#include "oss/fresnel.h"
#include "oss/oss.h"
#include "oss/phase.h"
#include "oss/ward.h"

namespace oss::py_bind {
namespace {

// Checks a value against its table row (ValueError naming it) and returns it.
double checked(std::string_view name, double v) {
  Material scratch;
  set_param(scratch, name, v);
  return v;
}

Vec3 checked_color(std::string_view name, const py::handle& obj) {
  Material scratch;
  set_param(scratch, name, to_param_value(name, obj));
  return std::get<Vec3>(get_param(scratch, name));
}

template <class Enum>
Enum checked_enum(std::string_view name, const std::string& choice) {
  Material scratch;
  set_param(scratch, name, choice);
  const auto& info = param_info(name);
  return scratch.*std::get<Enum Material::*>(info.field);
}

// A table default as a Python keyword default.
py::object default_of(std::string_view name) {
  const ParamInfo& info = param_info(name);
  if (info.type == ParamType::Color) return to_tuple(info.default_value);
  if (info.type == ParamType::Enum)
    return py::str(std::string(param_choices(info)[static_cast<std::size_t>(info.default_value.x)]));
  return py::float_(info.default_value.x);
}

DipoleConstants dipole_from(const py::handle& sigma_a, const py::handle& sigma_s, double eta) {
  const Vec3 sa = checked_color("sigma_a", sigma_a), ss = checked_color("sigma_s", sigma_s);
  for (int c = 0; c < 3; ++c)
    if (!(sa[c] + ss[c] > 0.0))
      throw py::value_error("parameters 'sigma_a' + 'sigma_s' must be > 0 in every channel");
  return DipoleConstants::from({sa, ss, checked("eta", eta)});
}

OssLayer layer_from(const py::handle& sigma_a, const py::handle& sigma_s, double g, double d,
                    double eta_t, double eta_b) {
  return {checked_color("sigma_a", sigma_a), checked_color("sigma_s", sigma_s), checked("g", g),
          checked("d", d), checked("eta_t", eta_t), checked("eta_b", eta_b)};
}

}  // namespace

void bind_formulas(py::module_& m) {
  using namespace pybind11::literals;

  m.def("P", [](double g) { return P_hg(checked("g", g)); }, "g"_a = default_of("g"),
        "Back-hemisphere integral of the Henyey-Greenstein phase function, paper eq. (5).");
  m.def("Fdr", [](double eta) { return Fdr(checked("eta", eta)); }, "eta"_a = default_of("eta"),
        "Diffuse Fresnel reflectance fit, paper eq. (4) (and its eta < 1 branch).");
  m.def("fresnel_dielectric",
        [](double cos_i, double eta) { return fresnel_dielectric(cos_i, checked("eta", eta)); },
        "cos_i"_a, "eta"_a = default_of("eta"),
        "Exact unpolarised Fresnel reflectance of a dielectric boundary.");
  m.def("fresnel_transmittance",
        [](double cos_i, double eta, const std::string& fresnel) {
          return fresnel_transmittance(cos_i, checked("eta", eta),
                                       checked_enum<FresnelMode>("fresnel", fresnel));
        },
        "cos_i"_a, "eta"_a = default_of("eta"), "fresnel"_a = default_of("fresnel"),
        "Ft = 1 - Fr (exact or Schlick).");

  m.def("f_ward",
        [](const py::handle& N, const py::handle& T, const py::handle& L, const py::handle& V,
           double alpha_x, double alpha_y, double rho_s, const std::string& ward_variant) {
          const WardParams p{checked("alpha_x", alpha_x), checked("alpha_y", alpha_y),
                             checked("rho_s", rho_s),
                             checked_enum<WardVariant>("ward_variant", ward_variant)};
          const Vec3 n = to_vec3("N", N);
          return f_ward(p, n, make_tangent_frame(n, to_vec3("T", T)), to_vec3("L", L),
                        to_vec3("V", V));
        },
        "N"_a, "T"_a, "L"_a, "V"_a, "alpha_x"_a = default_of("alpha_x"),
        "alpha_y"_a = default_of("alpha_y"), "rho_s"_a = default_of("rho_s"),
        "ward_variant"_a = default_of("ward_variant"),
        "Ward anisotropic BRDF value (sr^-1, no cosine), paper eq. (1).");

  m.def("R_d",
        [](double r, const py::handle& sigma_a, const py::handle& sigma_s, double eta) {
          return to_tuple(R_d(dipole_from(sigma_a, sigma_s, eta), r));
        },
        "r"_a, "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"),
        "eta"_a = default_of("eta"), "Dipole diffuse reflectance R_d(r) in mm^-2, paper eq. (3).");
  m.def("R_d",
        [](py::array_t<double, py::array::c_style | py::array::forcecast> r,
           const py::handle& sigma_a, const py::handle& sigma_s, double eta) {
          const DipoleConstants c = dipole_from(sigma_a, sigma_s, eta);
          const auto n = r.size();
          py::array_t<double> out({n, static_cast<py::ssize_t>(3)});
          auto o = out.mutable_unchecked<2>();
          const double* rd = r.data();
          for (py::ssize_t i = 0; i < n; ++i) {
            const Vec3 v = R_d(c, rd[i]);
            o(i, 0) = v.x, o(i, 1) = v.y, o(i, 2) = v.z;
          }
          return out;
        },
        "r"_a, "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"),
        "eta"_a = default_of("eta"), "R_d(r) for an array of radii: shape (n, 3).");
  m.def("R_d_total",
        [](const py::handle& sigma_a, const py::handle& sigma_s, double eta) {
          return to_tuple(R_d_total(dipole_from(sigma_a, sigma_s, eta)));
        },
        "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"),
        "eta"_a = default_of("eta"), "Total diffuse reflectance of the dipole (Jensen 2001, eq. 6).");
  m.def("S_d",
        [](double r, double cos_i, double cos_o, const py::handle& sigma_a,
           const py::handle& sigma_s, double eta, const std::string& fresnel) {
          return to_tuple(S_d(dipole_from(sigma_a, sigma_s, eta), r, cos_i, cos_o,
                              checked_enum<FresnelMode>("fresnel", fresnel)));
        },
        "r"_a, "cos_i"_a, "cos_o"_a, "sigma_a"_a = default_of("sigma_a"),
        "sigma_s"_a = default_of("sigma_s"), "eta"_a = default_of("eta"),
        "fresnel"_a = default_of("fresnel"), "Dipole diffusion term S_d, paper eq. (2).");
  m.def("dipole_constants",
        [](const py::handle& sigma_a, const py::handle& sigma_s, double eta) {
          const DipoleConstants c = dipole_from(sigma_a, sigma_s, eta);
          py::dict d;
          d["sigma_t"] = to_tuple(c.sigma_t);
          d["alpha"] = to_tuple(c.alpha);
          d["sigma_tr"] = to_tuple(c.sigma_tr);
          d["z_r"] = to_tuple(c.z_r);
          d["z_v"] = to_tuple(c.z_v);
          d["Fdr"] = c.Fdr;
          d["A"] = c.A;
          return d;
        },
        "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"),
        "eta"_a = default_of("eta"), "The per-material dipole constants (paper eq. (4)).");

  m.def("f_d",
        [](const py::handle& sigma_a, const py::handle& sigma_s, double g, double d, double eta_t,
           double eta_b) { return to_tuple(f_d(layer_from(sigma_a, sigma_s, g, d, eta_t, eta_b))); },
        "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"),
        "g"_a = default_of("g"), "d"_a = default_of("d"), "eta_t"_a = default_of("eta_t"),
        "eta_b"_a = default_of("eta_b"), "OSS subsurface colour, paper eq. (5), reading A.");
  m.def("f_d_exact",
        [](const py::handle& sigma_a, const py::handle& sigma_s, double g, double d, double eta_t,
           double eta_b) {
          return to_tuple(f_d_exact(layer_from(sigma_a, sigma_s, g, d, eta_t, eta_b)));
        },
        "sigma_a"_a = default_of("sigma_a"), "sigma_s"_a = default_of("sigma_s"),
        "g"_a = default_of("g"), "d"_a = default_of("d"), "eta_t"_a = default_of("eta_t"),
        "eta_b"_a = default_of("eta_b"), "Reading E of eq. (5), the exact-exponential oracle.");
  m.def("translucency",
        [](double dL, double rho_ts, double dL_min) {
          return oss_translucency(checked("rho_ts", rho_ts), dL, checked("dL_min", dL_min));
        },
        "dL"_a, "rho_ts"_a = default_of("rho_ts"), "dL_min"_a = default_of("dL_min"),
        "The translucency factor 20 rho_ts / dL^2.5 of eq. (6).");
}

}  // namespace oss::py_bind
