// X3D 4.0's materials as VRML97's Material (x3d_translator.h): PhysicalMaterial and
// UnlitMaterial's colours under the renderer's lighting, the one texture the renderer draws
// moved to the Appearance and the others said; visible FALSE; FontStyle's justify FIRST.
#include <algorithm>
#include <sstream>

#include "x3d_translator.h"

namespace tourgen::x3d_detail {

namespace {

/// True for X3D's materials: Material (3.x or 4.0), PhysicalMaterial, UnlitMaterial.
bool isX3dMaterial(const std::string& name) {
  return name == "Material" || name == "PhysicalMaterial" || name == "UnlitMaterial";
}

/// The field of an X3D 4.0 material whose texture the renderer draws (as the
/// Appearance's texture): Material.diffuseTexture, PhysicalMaterial.baseTexture,
/// UnlitMaterial.emissiveTexture.
std::string drawnTextureField(const std::string& material) {
  return material == "Material" ? "diffuseTexture" : material == "PhysicalMaterial" ? "baseTexture" : "emissiveTexture";
}

/// The first three numbers of `c` as a VRML97 colour.
std::string colour(const std::vector<double>& c) { return decimal(c[0]) + " " + decimal(c[1]) + " " + decimal(c[2]); }

}  // namespace

pugi::xml_node Translator::drawnTexture(pugi::xml_node m) {
  const std::string name = m.name();
  if (const pugi::xml_attribute use = m.attribute("USE")) {
    auto it = material_texture.find(use.value());
    if (it == material_texture.end()) return {};
    const pugi::xml_attribute def = it->second.attribute("DEF");
    if (!def) return it->second;  // written once more
    if (!scratch) scratch = std::make_unique<pugi::xml_document>();
    pugi::xml_node u = scratch->append_child(it->second.name());
    u.append_attribute("USE") = def.value();
    return u;
  }
  if (!isX3dMaterial(name)) return {};
  pugi::xml_node texture;
  for (pugi::xml_node c : m.children())
    if (c.type() == pugi::node_element && drawnTextureField(name) == c.attribute("containerField").value()) texture = c;
  if (const pugi::xml_attribute def = m.attribute("DEF")) {
    if (texture) material_texture[def.value()] = texture;
    else material_texture.erase(def.value());
  }
  return texture;
}

void Translator::hoistMaterialTexture(std::vector<std::pair<std::string, std::vector<pugi::xml_node>>>& fields) {
  auto field = [&](const char* f) {
    auto it = std::find_if(fields.begin(), fields.end(), [&](const auto& x) { return x.first == f; });
    return it == fields.end() ? pugi::xml_node() : it->second.front();
  };
  const pugi::xml_node material = field("material");
  appearance_textured = field("texture") != pugi::xml_node();
  if (!material || appearance_textured) return;
  const pugi::xml_node texture = drawnTexture(material);
  if (!texture) return;
  hoisted.insert(texture);
  fields.push_back({"texture", {texture}});
  appearance_textured = true;
}

bool Translator::materialTexture(const std::string& material, pugi::xml_node c, const std::string& container) {
  const std::string tail = "Texture";
  if (!isX3dMaterial(material) || container.size() <= tail.size() ||
      container.compare(container.size() - tail.size(), tail.size(), tail) != 0)
    return false;
  if (hoisted.count(c)) return true;
  skipDefsOf(c);
  out.notice("<" + material + "> " + container + " is not drawn: " +
                 (container == drawnTextureField(material)
                      ? std::string("the Appearance's own texture is drawn instead")
                      : "the renderer draws one texture, a material's diffuse (base) texture, and no " + container),
             lineOfOffset(c.offset_debug()));
  return true;
}

bool Translator::materialNumbers(pugi::xml_node e, const char* field, std::vector<double> defaults,
                                 std::vector<double>& v) {
  const std::string text = e.attribute(field).value();
  v.clear();
  std::string blanks = text;
  std::replace(blanks.begin(), blanks.end(), ',', ' ');
  std::istringstream in(blanks);
  for (double x; in >> x;) v.push_back(x);
  if (!(in.eof() && (v.empty() || v.size() == defaults.size())))
    return fail(line, "<" + std::string(e.name()) + "> " + field + "=\"" + text + "\" is not " +
                          (defaults.size() == 1 ? "a number" : std::to_string(defaults.size()) + " numbers"));
  if (v.empty()) v = std::move(defaults);
  for (double& x : v) x = std::clamp(x, 0.0, 1.0);
  return true;
}

// PhysicalMaterial (metallic m, roughness r, baseColor b; X3D defaults 1, 1, 1 1 1) under
// the renderer's Blinn-Phong lighting: diffuse = b (no environment to reflect, so a metal
// keeps its colour rather than going black); specular = F0 (1 - r), F0 = 0.04 (1 - m) + b m
// (glTF's reflectance at normal incidence), so a rough surface has no highlight;
// shininess = clamp((2 / a^2 - 2) / 128, 0, 1), a = r^2: the Blinn-Phong exponent that
// matches a GGX lobe of roughness a, over VRML97's 128.
// UnlitMaterial (emissiveColor e, default 1 1 1): black diffuse and specular, no ambient,
// glowing e; with a texture (the renderer textures only the diffuse colour) diffuse e, lit.
bool Translator::materialFields(pugi::xml_node e, const std::string& name,
                                const std::function<bool(std::string_view)>& given) {
  if (name == "PhysicalMaterial") {
    std::vector<double> base, metallic, roughness;
    if (!materialNumbers(e, "baseColor", {1, 1, 1}, base) || !materialNumbers(e, "metallic", {1}, metallic) ||
        !materialNumbers(e, "roughness", {1}, roughness))
      return false;
    if (!given("diffuseColor")) emit("  diffuseColor " + colour(base));
    const double m = metallic[0], r = roughness[0], a = r * r;
    std::vector<double> specular(3);
    for (int k = 0; k < 3; ++k) specular[k] = (0.04 * (1 - m) + base[k] * m) * (1 - r);
    emit("  specularColor " + colour(specular));
    emit("  shininess " + decimal(a > 0 ? std::clamp((2 / (a * a) - 2) / 128, 0.0, 1.0) : 1.0));
  }
  if (name == "UnlitMaterial") {
    std::vector<double> glow;
    if (!materialNumbers(e, "emissiveColor", {1, 1, 1}, glow)) return false;
    emit("  specularColor 0 0 0");
    if (appearance_textured) {
      out.notice("<UnlitMaterial> with a texture is drawn lit, its emissiveColor as the diffuse colour: the renderer "
                 "textures only the diffuse colour",
                 line);
      emit("  diffuseColor " + colour(glow));
      return true;
    }
    emit("  diffuseColor 0 0 0");
    emit("  ambientIntensity 0");
    if (!given("emissiveColor")) emit("  emissiveColor " + colour(glow));
  }
  return true;
}

std::string firstAsBegin(const std::string& raw) {
  std::string v = raw;
  for (std::size_t at; (at = v.find("\"FIRST\"")) != std::string::npos;) v.replace(at, 7, "\"BEGIN\"");
  return trimmed(v) == "FIRST" ? "BEGIN" : v;
}

bool Translator::invisible(pugi::xml_node e) {
  if (const pugi::xml_attribute use = e.attribute("USE")) return hidden_defs.count(use.value()) > 0;
  const std::string name = e.name();
  const std::string v = trimmed(e.attribute("visible").value());
  // CADLayer's visible is one flag per child in X3D 3 (MFBool): not this field.
  const bool hide = (v == "false" || v == "FALSE") && name != "CADLayer" && x3d::isX3dField(name, "visible");
  if (const pugi::xml_attribute def = e.attribute("DEF")) {
    if (hide) hidden_defs.insert(def.value());
    else hidden_defs.erase(def.value());
  }
  return hide;
}

}  // namespace tourgen::x3d_detail
