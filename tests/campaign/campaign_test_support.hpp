#pragma once
// Helpers shared by the campaign tests: scratch folders and small files.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace jamflow::campaign::testing {

/// A fresh, empty folder under the system temp dir, unique per process and name.
inline std::filesystem::path scratch_dir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("jamflow_campaign_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream(path) << text;
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A minimal valid base scene (stress control needs shear.stress).
inline std::string base_scene_text() {
  return "[particles]\ncount = 100\nvolume_fraction = 0.56\n[shear]\nstress = 5.0\nstrain = 0.05\n";
}

/// Writes scene.toml and campaign.toml (with `body` after the [campaign] table) into dir.
inline std::filesystem::path write_campaign(const std::filesystem::path& dir, const std::string& name,
                                            const std::string& body) {
  write_text(dir / "scenes" / "base.toml", base_scene_text());
  const auto file = dir / "campaign.toml";
  write_text(file, "[campaign]\nname = \"" + name + "\"\nbase = \"scenes/base.toml\"\nout = \"runs\"\n" + body);
  return file;
}

}  // namespace jamflow::campaign::testing
