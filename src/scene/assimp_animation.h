#pragma once
// Internal: a glTF file's node animations, as assimp reads them, as the Scene's AnimationSet
// (animation.h). One clock per animation (looped from t = 0, its cycle the animation's
// duration); per channel (translation, rotation, scale of a node) one curve and its route;
// one AnimNode per animated node that places meshes at or below it, with the static matrices
// between it and its nearest animated ancestor (or the world); every object moves with the
// nearest animated node at or above the node that placed it.
#include <cstdint>
#include <map>
#include <string>
#include <tuple>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "tourgen/base/diagnostics.h"
#include "tourgen/scene/scene.h"

struct aiScene;
struct aiNode;

namespace tourgen {

/// Per glTF channel (animation index, the node's name as assimp gives it: its "name", else
/// "nodes[i]", and the path: 'T' translation, 'R' rotation, 'S' scale) its sampler's
/// interpolation ("LINEAR", "STEP" or "CUBICSPLINE"), from the file's JSON (assimp 5.2 keeps
/// neither which paths a file animates nor how). Empty when the JSON is not readable here.
using GltfChannels = std::map<std::tuple<unsigned, std::string, char>, std::string>;
GltfChannels gltfChannels(const nlohmann::json& doc);

/// Fills scene.animation from ai's node animations (glTF: `channels` from gltfChannels).
/// `object_of` maps each node that placed meshes to its Scene object. STEP channels become
/// curves with each key doubled (a jump at the key); CUBICSPLINE is taken as linear between
/// its keys (one warning). One warning each, that channel or animation left out while the
/// rest loads: an animation whose duration is not > 0, a channel whose node is not in the
/// scene, whose keys are not finite or decrease, or beyond the bounds tourgen keeps; one
/// warning for morph or mesh channels and for skinned meshes (drawn at rest, not supported
/// yet), and for a node field two animations set (all play at once; the later wins).
/// Channels of nodes with no mesh at or below them move nothing drawn and are left out. A set
/// animationProblems() finds fault with is not kept (one warning naming the first problem).
void readAssimpAnimation(const aiScene* ai, const GltfChannels& channels,
                         const std::unordered_map<const aiNode*, std::uint32_t>& object_of, const std::string& path,
                         Scene& scene, Diagnostics& diag);

}  // namespace tourgen
