#pragma once
// The object-ID pass's files (render --ids) and the attribution of changed pixels to
// objects (tourgen diff on two sequences that both have them).
//
// Beside frame "frame_000123.png" the ID image "frame_000123.ids.png": a 16-bit grey PNG,
// one value per pixel (0 background, k + 1 the Scene's object k, 65535 the guide; see
// tourgen/renderer/renderer.h): what most of the pixel's samples show. And its edge image
// "frame_000123.edges.ids.png": per pixel another value some of its samples show (the
// other side of an edge, a part thinner than a pixel), 0 where all samples agree.
// Once per frames folder, objects.json names the values:
//   {"format": "tourgen object ids 1", "model": "...", "background": 0, "guide": 65535,
//    "objects": [{"value": 1, "name": "Press_2", "key": "Press_2", "triangles": 120,
//                 "box": [x0, y0, z0, x1, y1, z1], "shape": "9f…", "material": "3a…"}, …]}
// `key` is the name made unique in model order ("Press_2", then "Press_2#2"), so the same
// object is found again in another render of a changed model. `shape` is a hash of the
// object's triangles relative to its box's low corner (a move keeps it, a new shape does
// not), `material` a hash of its triangles' materials.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tourgen/imagediff/image_diff.h"

namespace tourgen {

struct IdObject {
  uint16_t value = 0;
  std::string name, key;
  long triangles = 0;
  std::array<float, 6> box{};  ///< world [m]: min x, y, z, max x, y, z
  std::string shape_hash, material_hash;
};

struct IdObjects {
  std::string model;              ///< the model file the frames show
  std::vector<IdObject> objects;  ///< values 1..65534, each once
};

constexpr const char* kIdObjectsFile = "objects.json";
constexpr uint16_t kIdValueGuide = 65535;

/// "frame_000123.png" -> "frame_000123.ids.png" and "frame_000123.edges.ids.png"; true
/// when `name` is either's name (".ids.png" at its end).
std::string idImageName(const std::string& frame_name);
std::string idEdgeImageName(const std::string& frame_name);
bool isIdImageName(const std::string& name);

/// objects.json: false with `why` naming the field. The reader bounds the file (64 MB),
/// checks every field's type and that each value 1..65534 is named at most once.
bool writeIdObjects(const std::string& path, const IdObjects& objects, std::string& why);
bool readIdObjects(const std::string& path, IdObjects& objects, std::string& why);

/// How an object differs between the models of A and B (objects.json of each), as flags.
enum ModelChange : unsigned {
  kModelSame = 0,
  kModelMoved = 1,       ///< same shape and material, its box elsewhere
  kModelShape = 2,       ///< its triangles (relative to its box) differ
  kModelMaterial = 4,    ///< its materials differ
  kModelAppeared = 8,    ///< in B's model only
  kModelGone = 16,       ///< in A's model only
};
/// "moved by (1.50, 0.00, -0.20) m", "shape changed", "appeared", "unchanged" …
std::string modelChangeText(unsigned change, const std::array<float, 3>& moved_by_m);

/// The objects of A and B matched by key, and the changed pixels of frames attributed to
/// them.
///
/// Attribution of a changed pixel (FrameDiff's mask): where A's and B's IDs name the same
/// object, its colour changed there — unless that object is unchanged in the model and a
/// changed object is named within one pixel by either side's ID or edge image (samples of
/// the changed neighbour blended in), then it goes to that neighbour: as a colour change
/// if the neighbour changed its material only, else as its silhouette. Where they name two
/// objects, a silhouette moved there: the pixel goes to those of the two that changed in
/// the model, or to both when neither did (a change the models do not explain).
class ChangeAttribution {
 public:
  struct Entry {
    std::string key, name;  ///< entries 0, 1, 2: "(background)", "(guide)", "(value not in objects.json)"
    unsigned change = kModelSame;
    std::array<float, 3> moved_by_m{};
  };
  struct Counts {
    long silhouette_px = 0, colour_px = 0;
  };

  ChangeAttribution(const IdObjects& a, const IdObjects& b);
  const std::vector<Entry>& entries() const { return entries_; }
  /// Per entry, the changed pixels of one frame (entries() order). ids_*, edges_*: the two
  /// sides' ID and edge images, the size of `d`.
  std::vector<Counts> attribute(const FrameDiff& d, const uint16_t* ids_a, const uint16_t* ids_b,
                                const uint16_t* edges_a, const uint16_t* edges_b) const;

 private:
  std::vector<Entry> entries_;
  std::vector<int> entry_of_a_, entry_of_b_;  // by ID value (65536 each)
};

}  // namespace tourgen
