#pragma once
// Mesh readers beside load_obj (scene.h): glTF 2.0 (.gltf/.glb), PLY and STL. Each adds
// to an existing Scene the way load_obj does: `transform` (row-major 3x4 affine, nullptr =
// identity) is applied to every vertex, a mirroring transform reverses each face's vertex
// order, surface names that clash with earlier meshes are prefixed with the file's stem,
// degenerate faces are dropped and warped polygons split, each with a line in
// Scene::warnings. Errors are InputError naming the file and the position (line for text
// files; "byte N" for binary ones; mesh/primitive/accessor index for glTF).
// docs/scene-format.md has the accepted subsets.
#include <filesystem>
#include <optional>
#include <string>

#include "rad/meshing/scene.h"

namespace rad::meshing {

/// The mesh formats load_scene and the TOML [[mesh]] table read, by file extension
/// (case-insensitive: ".OBJ" is .obj).
enum class MeshFormat { obj, gltf, ply, stl };
/// nullopt for an extension that is none of .obj, .gltf, .glb, .ply, .stl.
std::optional<MeshFormat> mesh_format_of(const std::filesystem::path& path);

/// Reads a glTF 2.0 file (.gltf with external or base64 buffers, or .glb): the meshes
/// of the default scene (scene 0 if none is marked) through the node hierarchy. glTF
/// positions are metres; they are divided by scene.meters_per_unit (into scene units)
/// and then `transform` is applied. One surface per node with a mesh (the node's name,
/// else the mesh's, else "node_<i>"); materials from baseColorFactor (reflectance) and
/// emissiveFactor x KHR_materials_emissive_strength (radiance: E = pi x that); point
/// and spot lights of KHR_lights_punctual become PointLight (power per channel 4 pi I /
/// 683 W x colour; a spot's cone along its node's -z). Directional lights and points/lines
/// primitives are refused.
void load_gltf(const std::filesystem::path& path, Scene& scene, const double transform[12]);

/// Reads a PLY file (ascii, binary_little_endian or binary_big_endian): `vertex` x, y, z
/// and `face` vertex_indices (or vertex_index) lists, in scene units; every face gets
/// `material` (added to the scene, shared if an identical one exists) and the surface
/// `surface` (empty: the file's stem).
void load_ply(const std::filesystem::path& path, Scene& scene, const double transform[12],
              const Material& material, const std::string& surface = "");

/// Reads an STL file (ascii or binary, told apart by the size 84 + 50 n of a binary
/// file), in scene units; facet normals are ignored, the winding is kept (counter-
/// clockwise seen from the lit side). Material and surface as for load_ply.
void load_stl(const std::filesystem::path& path, Scene& scene, const double transform[12],
              const Material& material, const std::string& surface = "");

}  // namespace rad::meshing
