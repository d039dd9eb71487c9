#pragma once
// Sheet material of the bulge model: isotropic elasticity plus Swift
// hardening sigma = K (eps0 + eps_p)^n (effective stress, effective plastic
// strain). Material files are JSON (docs/press.md, examples/press/*.json).
#include <filesystem>
#include <string>

namespace anamorph::press {

struct Material {
  std::string name = "304";
  double youngs_modulus_mpa = 193000.0;  // E
  double poisson_ratio = 0.29;           // nu
  double k_mpa = 1275.0;                 // Swift strength coefficient K
  double eps0 = 0.0245;                  // Swift pre-strain (initial yield K eps0^n)
  double n = 0.45;                       // Swift hardening exponent
  // Throws anamorph::Error naming the field, its value and the rule.
  void Check() const;
  double YieldStressMpa() const;  // K eps0^n
};

// Annealed AISI 304 and 316 (handbook K and n, eps0 from a 0.2 % proof
// stress of about 240 MPa).
Material Stainless304();
Material Stainless316();

// "304", "316" or a path to a material file (relative paths against `base`).
Material ResolveMaterial(const std::string& name_or_path, const std::filesystem::path& base = {});
Material LoadMaterial(const std::filesystem::path& path);
// Parses a material from JSON text; `where` names the source in messages.
Material ParseMaterial(const std::string& json_text, const std::string& where);
std::string MaterialToJson(const Material& material);
void SaveMaterial(const std::filesystem::path& path, const Material& material);

}  // namespace anamorph::press
