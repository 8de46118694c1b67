#pragma once
// The guide's avatar: a simple, recognisable human figure built in code (head, hair,
// torso, arms, legs, shoes), posed for one frame of a walk cycle. World frame (DESIGN.md):
// +Y up, metres; the figure stands on its feet point and faces its heading.
#include <cstdint>
#include <vector>

namespace tourgen {

enum class AvatarPart : uint8_t { Skin = 0, Shirt = 1, Trousers = 2, Shoes = 3, Hair = 4 };
constexpr int kAvatarParts = 5;

struct AvatarPose {
  double x_m = 0, y_m = 0, z_m = 0;  ///< the point between the feet, on the floor (world)
  double heading_rad = 0;            ///< map frame: counter-clockwise seen from above, 0 = +x,
                                     ///< so the figure faces world (cos h, 0, -sin h)
  double phase_rad = 0;              ///< walk cycle phase: 2 pi per two steps
  double stride = 0;                 ///< swing amplitude 0 (standing still) .. 1 (full walk)
};

/// Triangles like Scene's (9 floats per triangle, positions and unit normals at the same
/// offsets, counter-clockwise seen from outside), one part per triangle for its colour.
struct AvatarMesh {
  std::vector<float> positions, normals;
  std::vector<AvatarPart> parts;
  std::size_t triangleCount() const { return parts.size(); }
};

/// The figure `height_m` tall (head top), posed. Deterministic; a few thousand triangles.
AvatarMesh buildAvatar(const AvatarPose& pose, double height_m = 1.75);

/// The part colours (linear RGB in [0, 1]): a high-visibility vest, dark trousers, so the
/// guide stands out in a grey factory.
void avatarColour(AvatarPart part, float rgb[3]);

}  // namespace tourgen
