// The ID pass's files and the attribution of changed pixels to objects (see object_ids.h).
#include "tourgen/imagediff/object_ids.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tourgen/base/json_text.h"

namespace tourgen {
namespace {

constexpr const char* kFormat = "tourgen object ids 1";
constexpr std::size_t kMaxFileBytes = 64u << 20;
/// How far (pixels) from a changed object's ID or edge values a changed pixel of an
/// unchanged object is taken for that object's edge: a pixel's resolved colour holds the
/// samples of up to four surfaces, its two images name two, the neighbours' the rest.
constexpr int kEdgeReachPx = 1;

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

std::string idImageName(const std::string& frame_name) {
  const std::string stem = endsWith(frame_name, ".png") ? frame_name.substr(0, frame_name.size() - 4) : frame_name;
  return stem + ".ids.png";
}

std::string idEdgeImageName(const std::string& frame_name) {
  const std::string stem = endsWith(frame_name, ".png") ? frame_name.substr(0, frame_name.size() - 4) : frame_name;
  return stem + ".edges.ids.png";
}

bool isIdImageName(const std::string& name) { return endsWith(name, ".ids.png"); }

bool writeIdObjects(const std::string& path, const IdObjects& objects, std::string& why) {
  nlohmann::json list = nlohmann::json::array();
  for (const IdObject& o : objects.objects)
    list.push_back({{"value", o.value},
                    {"name", o.name},
                    {"key", o.key},
                    {"triangles", o.triangles},
                    {"box", o.box},
                    {"shape", o.shape_hash},
                    {"material", o.material_hash}});
  const nlohmann::json j = {{"format", kFormat}, {"model", objects.model}, {"background", 0},
                            {"guide", kIdValueGuide}, {"objects", list}};
  std::ofstream out(path, std::ios::binary);
  out << jsonText(j, 1) << "\n";
  out.close();
  if (!out) {
    why = "cannot write " + path;
    return false;
  }
  return true;
}

bool readIdObjects(const std::string& path, IdObjects& objects, std::string& why) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    why = path + ": cannot be read";
    return false;
  }
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0 || static_cast<unsigned long long>(size) > kMaxFileBytes) {
    why = path + ": larger than " + std::to_string(kMaxFileBytes >> 20) + " MB; not an objects.json of render --ids";
    return false;
  }
  in.seekg(0);
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), size);
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) {
    why = path + ": not JSON (an objects.json written by render --ids is expected)";
    return false;
  }
  if (!j.contains("format") || j["format"] != kFormat) {
    why = path + ": field \"format\" is not \"" + std::string(kFormat) + "\"";
    return false;
  }
  if (!j.contains("objects") || !j["objects"].is_array()) {
    why = path + ": field \"objects\" is missing or not a list";
    return false;
  }
  IdObjects out;
  if (j.contains("model") && j["model"].is_string()) out.model = j["model"].get<std::string>();
  std::vector<bool> seen(65536, false);
  std::size_t k = 0;
  for (const nlohmann::json& o : j["objects"]) {
    const std::string where = path + ": objects[" + std::to_string(k++) + "]";
    if (!o.is_object()) {
      why = where + " is not an object";
      return false;
    }
    auto str = [&](const char* field, std::string& v) {
      if (!o.contains(field) || !o[field].is_string()) {
        why = where + "." + field + " is missing or not text";
        return false;
      }
      v = o[field].get<std::string>();
      return true;
    };
    IdObject x;
    if (!o.contains("value") || !o["value"].is_number_unsigned() || o["value"].get<unsigned long long>() < 1 ||
        o["value"].get<unsigned long long>() >= kIdValueGuide) {
      why = where + ".value is not a whole number in 1..65534";
      return false;
    }
    x.value = static_cast<uint16_t>(o["value"].get<unsigned long long>());
    if (seen[x.value]) {
      why = where + ".value " + std::to_string(x.value) + " names a second object";
      return false;
    }
    seen[x.value] = true;
    if (!str("name", x.name) || !str("key", x.key) || !str("shape", x.shape_hash) || !str("material", x.material_hash))
      return false;
    if (!o.contains("triangles") || !o["triangles"].is_number_unsigned()) {
      why = where + ".triangles is not a whole number";
      return false;
    }
    x.triangles = static_cast<long>(std::min<unsigned long long>(o["triangles"].get<unsigned long long>(), 1ull << 40));
    if (!o.contains("box") || !o["box"].is_array() || o["box"].size() != 6) {
      why = where + ".box is not a list of 6 numbers";
      return false;
    }
    for (int c = 0; c < 6; ++c) {
      const nlohmann::json& v = o["box"][static_cast<std::size_t>(c)];
      if (!v.is_number() || !std::isfinite(v.get<double>())) {
        why = where + ".box[" + std::to_string(c) + "] is not a finite number";
        return false;
      }
      x.box[static_cast<std::size_t>(c)] = v.get<float>();
    }
    out.objects.push_back(std::move(x));
  }
  objects = std::move(out);
  return true;
}

std::string modelChangeText(unsigned change, const std::array<float, 3>& d) {
  if (change & kModelAppeared) return "appeared";
  if (change & kModelGone) return "gone";
  std::string s;
  auto add = [&](const std::string& part) { s += (s.empty() ? "" : ", ") + part; };
  if (change & kModelMoved) {
    char b[96];
    std::snprintf(b, sizeof b, "moved by (%.2f, %.2f, %.2f) m", d[0], d[1], d[2]);
    add(b);
  }
  if (change & kModelShape) add("shape changed");
  if (change & kModelMaterial) add("material changed");
  return s.empty() ? "unchanged" : s;
}

ChangeAttribution::ChangeAttribution(const IdObjects& a, const IdObjects& b)
    : entry_of_a_(65536, 0), entry_of_b_(65536, 0) {
  entries_.push_back({"(background)", "(background)", kModelSame, {}});
  entries_.push_back({"(guide)", "(guide)", kModelSame, {}});
  entries_.push_back({"(value not in objects.json)", "(value not in objects.json)", kModelSame, {}});
  std::fill(entry_of_a_.begin() + 1, entry_of_a_.end(), 2);
  std::fill(entry_of_b_.begin() + 1, entry_of_b_.end(), 2);
  entry_of_a_[kIdValueGuide] = entry_of_b_[kIdValueGuide] = 1;
  std::map<std::string, int> by_key;
  std::map<std::string, const IdObject*> in_a;
  for (const IdObject& o : a.objects) {
    by_key.emplace(o.key, static_cast<int>(entries_.size()));
    if (by_key[o.key] == static_cast<int>(entries_.size())) entries_.push_back({o.key, o.name, kModelGone, {}});
    entry_of_a_[o.value] = by_key[o.key];
    in_a[o.key] = &o;
  }
  for (const IdObject& o : b.objects) {
    auto it = by_key.find(o.key);
    if (it == by_key.end()) {
      it = by_key.emplace(o.key, static_cast<int>(entries_.size())).first;
      entries_.push_back({o.key, o.name, kModelAppeared, {}});
    } else if (in_a.count(o.key)) {
      const IdObject& p = *in_a[o.key];
      Entry& e = entries_[static_cast<std::size_t>(it->second)];
      e.change = kModelSame;
      if (p.shape_hash != o.shape_hash || p.triangles != o.triangles) e.change |= kModelShape;
      if (p.material_hash != o.material_hash) e.change |= kModelMaterial;
      bool moved = false;
      for (int c = 0; c < 3; ++c) {
        e.moved_by_m[static_cast<std::size_t>(c)] = o.box[static_cast<std::size_t>(c)] - p.box[static_cast<std::size_t>(c)];
        moved |= std::fabs(e.moved_by_m[static_cast<std::size_t>(c)]) > 1e-4f;
      }
      if (moved && !(e.change & kModelShape)) e.change |= kModelMoved;
      if (moved && (e.change & kModelShape)) e.moved_by_m = {};
    }
    entry_of_b_[o.value] = it->second;
  }
}

std::vector<ChangeAttribution::Counts> ChangeAttribution::attribute(const FrameDiff& d, const uint16_t* ids_a,
                                                                    const uint16_t* ids_b, const uint16_t* edges_a,
                                                                    const uint16_t* edges_b) const {
  std::vector<Counts> counts(entries_.size());
  const int w = d.width, h = d.height;
  auto changed = [&](int e) { return entries_[static_cast<std::size_t>(e)].change != kModelSame; };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::size_t p = static_cast<std::size_t>(y) * w + x;
      if (d.mask.empty() || d.mask[p] != kPixelChanged) continue;
      const int ea = entry_of_a_[ids_a[p]], eb = entry_of_b_[ids_b[p]];
      if (ea != eb) {
        const bool ca = changed(ea), cb = changed(eb);
        if (ca || !cb) counts[static_cast<std::size_t>(ea)].silhouette_px++;
        if (cb || !ca) counts[static_cast<std::size_t>(eb)].silhouette_px++;
        continue;
      }
      // Samples of a changed object in the pixel or next to it (its ID or edge value)?
      int to = ea;
      if (!changed(ea))
        for (int dy = -kEdgeReachPx; dy <= kEdgeReachPx && to == ea; ++dy)
          for (int dx = -kEdgeReachPx; dx <= kEdgeReachPx && to == ea; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= w || ny >= h) continue;
            const std::size_t q = static_cast<std::size_t>(ny) * w + nx;
            for (const int e : {entry_of_a_[edges_a[q]], entry_of_b_[edges_b[q]], entry_of_a_[ids_a[q]], entry_of_b_[ids_b[q]]})
              if (to == ea && changed(e)) to = e;
          }
      // An edge pixel shows the neighbour's colour change, or its silhouette's move.
      const bool outline = (entries_[static_cast<std::size_t>(to)].change & ~unsigned(kModelMaterial)) != 0;
      if (to != ea && outline) counts[static_cast<std::size_t>(to)].silhouette_px++;
      else counts[static_cast<std::size_t>(to)].colour_px++;
    }
  return counts;
}

}  // namespace tourgen
