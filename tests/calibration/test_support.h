#pragma once
// Helpers shared by the calibration tests.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "core/model.h"
#include "photochromic/material.h"

namespace habanero::calibration::testing {

/// A fresh directory under the system's temporary folder, removed with the object.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(std::filesystem::temp_directory_path() /
              ("habanero-calibration-" + name + "-" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

inline void write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The shipped floor material (models/floor/phormica.xml): the prior of the fits.
inline photochromic::PhotochromicMaterial shipped_prior() {
  return photochromic::load_photochromic_material(
      core::ModelDocument::load_file(HABANERO_MODELS_DIR "/floor/phormica.xml"));
}

}  // namespace habanero::calibration::testing
