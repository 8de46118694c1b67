// The ID pass's objects.json (written, read back, every bad field refused) and the
// attribution of changed pixels to objects, on ID images made by hand.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "test_paths.h"
#include "tourgen/imagediff/image_diff.h"
#include "tourgen/imagediff/object_ids.h"

namespace fs = std::filesystem;

namespace tourgen {
namespace {

IdObject object(uint16_t value, const std::string& key, float x0, const std::string& shape = "s", const std::string& mat = "m") {
  IdObject o;
  o.value = value, o.name = key, o.key = key, o.triangles = 12;
  o.box = {x0, 0, 0, x0 + 1, 1, 1};
  o.shape_hash = shape, o.material_hash = mat;
  return o;
}

class ObjectIds : public ::testing::Test {
 protected:
  std::string write(const std::string& text) { return scratch_.write("objects.json", text); }
  test::ScratchDir scratch_{"test_object_ids"};  // made new; only it is removed (test_paths.h)
  const fs::path& dir_ = scratch_.dir;
};

TEST_F(ObjectIds, WrittenAndReadBack) {
  IdObjects ids;
  ids.model = "hall.wrl";
  ids.objects = {object(1, "Floor", 0), object(2, "Press_2", 3.5f)};
  std::string why;
  const std::string p = (dir_ / "objects.json").string();
  ASSERT_TRUE(writeIdObjects(p, ids, why)) << why;
  IdObjects back;
  ASSERT_TRUE(readIdObjects(p, back, why)) << why;
  EXPECT_EQ(back.model, "hall.wrl");
  ASSERT_EQ(back.objects.size(), 2u);
  EXPECT_EQ(back.objects[1].value, 2);
  EXPECT_EQ(back.objects[1].key, "Press_2");
  EXPECT_FLOAT_EQ(back.objects[1].box[3], 4.5f);
  EXPECT_EQ(idImageName("frame_000007.png"), "frame_000007.ids.png");
  EXPECT_EQ(idEdgeImageName("frame_000007.png"), "frame_000007.edges.ids.png");
  EXPECT_TRUE(isIdImageName("frame_000007.edges.ids.png"));
  EXPECT_FALSE(isIdImageName("frame_000007.png"));
}

TEST_F(ObjectIds, EveryBadFieldIsRefusedNamingIt) {
  const std::string good = R"({"value": 1, "name": "A", "key": "A", "triangles": 2, "box": [0,0,0,1,1,1], "shape": "s", "material": "m"})";
  auto doc = [](const std::string& objects) { return R"({"format": "tourgen object ids 1", "objects": [)" + objects + "]}"; };
  const struct {
    std::string text, says;
  } cases[] = {
      {"not json", "not JSON"},
      {"[1, 2]", "not JSON"},
      {R"({"format": "other", "objects": []})", "field \"format\""},
      {R"({"format": "tourgen object ids 1"})", "field \"objects\""},
      {doc("3"), "objects[0] is not an object"},
      {doc(R"({"value": 0, "name": "A"})"), "objects[0].value is not a whole number in 1..65534"},
      {doc(R"({"value": 65535})"), "objects[0].value is not a whole number in 1..65534"},
      {doc(R"({"value": -2})"), "objects[0].value is not a whole number"},
      {doc(R"({"value": 1.5})"), "objects[0].value is not a whole number"},
      {doc(good + "," + good), "objects[1].value 1 names a second object"},
      {doc(R"({"value": 1, "name": 7, "key": "A", "shape": "s", "material": "m"})"), "objects[0].name is missing or not text"},
      {doc(R"({"value": 1, "name": "A", "key": "A", "shape": "s", "material": "m", "triangles": 2, "box": [0,0,1]})"),
       "objects[0].box is not a list of 6 numbers"},
      {doc(R"({"value": 1, "name": "A", "key": "A", "shape": "s", "material": "m", "triangles": 2, "box": [0,0,0,1,1,"x"]})"),
       "objects[0].box[5] is not a finite number"},
      {doc(R"({"value": 1, "name": "A", "key": "A", "shape": "s", "material": "m", "triangles": "2", "box": [0,0,0,1,1,1]})"),
       "objects[0].triangles is not a whole number"},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.text);
    IdObjects out;
    std::string why;
    EXPECT_FALSE(readIdObjects(write(c.text), out, why));
    EXPECT_NE(why.find("objects.json"), std::string::npos) << why;
    EXPECT_NE(why.find(c.says), std::string::npos) << why;
  }
  IdObjects out;
  std::string why;
  EXPECT_FALSE(readIdObjects((dir_ / "none.json").string(), out, why));
  EXPECT_NE(why.find("cannot be read"), std::string::npos) << why;
  {
    std::ofstream big(dir_ / "big.json");
    big << std::string(65u << 20, ' ');
  }
  EXPECT_FALSE(readIdObjects((dir_ / "big.json").string(), out, why));
  EXPECT_NE(why.find("larger than 64 MB"), std::string::npos) << why;
}

/// ID images made by hand: a wall (value 1) everywhere, a box (value 2, or `box_value`) over
/// columns [x0, x0 + 6) of rows [4, 10).
std::vector<uint16_t> scene(int w, int h, int x0, uint16_t box_value = 2) {
  std::vector<uint16_t> ids(static_cast<std::size_t>(w) * h, 1);
  for (int y = 4; y < 10; ++y)
    for (int x = x0; x < x0 + 6 && x < w; ++x) ids[static_cast<std::size_t>(y) * w + x] = box_value;
  return ids;
}

/// A FrameDiff whose changed pixels are where `a` and `b` differ, plus `extra` pixels.
FrameDiff changedWhere(const std::vector<uint16_t>& a, const std::vector<uint16_t>& b, int w, int h,
                       const std::vector<int>& extra = {}) {
  FrameDiff d;
  d.width = w, d.height = h;
  d.mask.assign(a.size(), kPixelSame);
  for (std::size_t p = 0; p < a.size(); ++p)
    if (a[p] != b[p]) d.mask[p] = kPixelChanged;
  for (int p : extra) d.mask[static_cast<std::size_t>(p)] = kPixelChanged;
  return d;
}

long total(const ChangeAttribution::Counts& c) { return c.silhouette_px + c.colour_px; }

TEST_F(ObjectIds, AMovedBoxIsItsSilhouetteAndNothingElse) {
  const int w = 24, h = 14;
  IdObjects a, b;
  a.objects = {object(1, "Wall", 0), object(2, "Box", 5)};
  b.objects = {object(1, "Wall", 0), object(2, "Box", 8)};  // the same shape, 3 m along
  const ChangeAttribution at(a, b);
  ASSERT_EQ(at.entries().size(), 5u);  // background, guide, unnamed, Wall, Box
  EXPECT_EQ(at.entries()[4].key, "Box");
  EXPECT_EQ(at.entries()[4].change, unsigned(kModelMoved));
  EXPECT_EQ(modelChangeText(at.entries()[4].change, at.entries()[4].moved_by_m), "moved by (3.00, 0.00, 0.00) m");
  EXPECT_EQ(at.entries()[3].change, unsigned(kModelSame));
  const std::vector<uint16_t> ia = scene(w, h, 5), ib = scene(w, h, 8), none(ia.size(), 0);
  // A wall pixel beside the box's new place changed too (its edge blended): the box's.
  const int beside = 4 * w + 14;
  const FrameDiff d = changedWhere(ia, ib, w, h, {beside});
  const auto c = at.attribute(d, ia.data(), ib.data(), none.data(), none.data());
  EXPECT_EQ(total(c[3]), 0) << "the wall behind is not named";
  EXPECT_EQ(c[4].silhouette_px, 6 * 6 + 1);  // 3 columns vacated + 3 covered, 6 rows; the edge pixel
  EXPECT_EQ(c[4].colour_px, 0);
  // A changed wall pixel far from the box is the wall's: a change the models do not explain.
  const FrameDiff far = changedWhere(ia, ia, w, h, {12 * w + 1});
  const auto cf = at.attribute(far, ia.data(), ia.data(), none.data(), none.data());
  EXPECT_EQ(cf[3].colour_px, 1);
  EXPECT_EQ(total(cf[4]), 0);
  // ... unless its edge value names the box (a sliver of it in the pixel's samples).
  std::vector<uint16_t> edges(ia.size(), 0);
  edges[12 * w + 1] = 2;
  const auto ce = at.attribute(far, ia.data(), ia.data(), edges.data(), none.data());
  EXPECT_EQ(total(cf[3]) - total(ce[3]), 1);
  EXPECT_EQ(ce[4].silhouette_px, 1);
}

TEST_F(ObjectIds, ARecolouredBoxIsAColourChangeAndAnObjectThatAppearsOrGoesIsNamed) {
  const int w = 24, h = 14;
  IdObjects a, b, c;
  a.objects = {object(1, "Wall", 0), object(2, "Box", 5)};
  b.objects = {object(1, "Wall", 0), object(2, "Box", 5, "s", "blue")};
  c.objects = {object(1, "Wall", 0), object(7, "Pallet", 5, "p")};  // another value: keys match, values need not
  const std::vector<uint16_t> ia = scene(w, h, 5), none(ia.size(), 0);
  {
    const ChangeAttribution at(a, b);
    EXPECT_EQ(at.entries()[4].change, unsigned(kModelMaterial));
    std::vector<int> box;
    for (int p = 0; p < w * h; ++p)
      if (ia[static_cast<std::size_t>(p)] == 2) box.push_back(p);
    const auto counts = at.attribute(changedWhere(ia, ia, w, h, box), ia.data(), ia.data(), none.data(), none.data());
    EXPECT_EQ(counts[4].colour_px, 36);
    EXPECT_EQ(counts[4].silhouette_px, 0);
    EXPECT_EQ(total(counts[3]), 0);
  }
  const ChangeAttribution at(a, c);
  ASSERT_EQ(at.entries().size(), 6u);
  EXPECT_EQ(at.entries()[4].key, "Box");
  EXPECT_EQ(at.entries()[4].change, unsigned(kModelGone));
  EXPECT_EQ(at.entries()[5].key, "Pallet");
  EXPECT_EQ(at.entries()[5].change, unsigned(kModelAppeared));
  const std::vector<uint16_t> ic = scene(w, h, 5, 7);
  std::vector<int> all;
  for (int p = 0; p < w * h; ++p)
    if (ia[static_cast<std::size_t>(p)] == 2) all.push_back(p);
  const auto counts = at.attribute(changedWhere(ia, ia, w, h, all), ia.data(), ic.data(), none.data(), none.data());
  EXPECT_EQ(counts[4].silhouette_px, 36);  // where the box was, the pallet is: both named
  EXPECT_EQ(counts[5].silhouette_px, 36);
  EXPECT_EQ(total(counts[3]), 0);
}

}  // namespace
}  // namespace tourgen
