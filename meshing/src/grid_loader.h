#pragma once
// The `[scene]` table and the `[[grid]]` tables of a .toml scene (private to meshing;
// toml_loader.cpp calls them). docs/scene-format.md documents the keys.
#include <filesystem>

#include <toml++/toml.h>

#include "rad/meshing/scene.h"

namespace rad::meshing::detail {

/// `[scene]`: quantities = "radiometric" | "photometric". Throws InputError (file:line).
void read_scene_table(const toml::node& node, const std::string& file, Scene& scene);

/// Every table of a `[[grid]]` array, appended to scene.grids. `scene_path`: relative
/// `points` files are found beside it. Throws InputError (file:line).
void read_grid_tables(const toml::node& node, const std::filesystem::path& scene_path, Scene& scene);

}  // namespace rad::meshing::detail
