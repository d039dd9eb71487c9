#include "anamorph/press/material.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "anamorph/mesh/atomic_file.h"
#include "anamorph/mesh/byte_reader.h"
#include "anamorph/mesh/error.h"
#include "anamorph/mesh/json_reader.h"

namespace anamorph::press {

namespace {
void Require(bool ok, const std::string& field, double value, const std::string& rule) {
  if (ok) return;
  std::ostringstream s;
  s << "material." << field << " = " << value << ": " << rule;
  throw Error(s.str());
}
}  // namespace

void Material::Check() const {
  Require(youngs_modulus_mpa > 0.0 && std::isfinite(youngs_modulus_mpa), "youngs_modulus_mpa", youngs_modulus_mpa, "must be > 0");
  Require(poisson_ratio >= 0.0 && poisson_ratio < 0.5, "poisson_ratio", poisson_ratio, "must be in [0, 0.5)");
  Require(k_mpa > 0.0 && std::isfinite(k_mpa), "k_mpa", k_mpa, "must be > 0");
  Require(eps0 > 0.0 && eps0 < 1.0, "eps0", eps0, "must be in (0, 1)");
  Require(n > 0.0 && n < 1.0, "n", n, "must be in (0, 1)");
  Require(YieldStressMpa() < youngs_modulus_mpa * 0.05, "k_mpa", k_mpa, "gives an initial yield stress above 5 % of E; check units (MPa)");
}

double Material::YieldStressMpa() const { return k_mpa * std::pow(eps0, n); }

// Fields in the order of Material: name, E, nu, K, eps0, n.
Material Stainless304() { return {"304", 193000.0, 0.29, 1275.0, 0.0245, 0.45}; }

Material Stainless316() { return {"316", 193000.0, 0.30, 1160.0, 0.0195, 0.40}; }

Material ParseMaterial(const std::string& text, const std::string& where) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": not valid JSON (" + e.what() + ")");
  }
  Material m;
  m.name = "custom";
  JsonReader r(j, where + ": material");
  r.Allow("comment");
  r.Allow("fitted_from");
  r.Get("name", m.name);
  r.Get("youngs_modulus_mpa", m.youngs_modulus_mpa);
  r.Get("poisson_ratio", m.poisson_ratio);
  m.k_mpa = r.Number("k_mpa");
  m.eps0 = r.Number("eps0");
  m.n = r.Number("n");
  r.Finish();
  try {
    m.Check();
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  return m;
}

Material LoadMaterial(const std::filesystem::path& path) {
  return ParseMaterial(ReadFileBytes(path, "material file " + path.string()), "material file " + path.string());
}

Material ResolveMaterial(const std::string& name_or_path, const std::filesystem::path& base) {
  if (name_or_path == "304") return Stainless304();
  if (name_or_path == "316") return Stainless316();
  std::filesystem::path p(name_or_path);
  if (p.is_relative() && !base.empty()) p = base / p;
  if (!std::filesystem::exists(p))
    throw Error("material \"" + name_or_path + "\": neither 304, 316 nor an existing material file (" + p.string() + ")");
  return LoadMaterial(p);
}

std::string MaterialToJson(const Material& m) {
  nlohmann::json j = {{"name", m.name}, {"youngs_modulus_mpa", m.youngs_modulus_mpa}, {"poisson_ratio", m.poisson_ratio},
                      {"k_mpa", m.k_mpa}, {"eps0", m.eps0}, {"n", m.n}};
  return j.dump(2) + "\n";
}

void SaveMaterial(const std::filesystem::path& path, const Material& m) { WriteTextAtomically(path, MaterialToJson(m)); }

}  // namespace anamorph::press
