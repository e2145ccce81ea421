#pragma once
// `habanero validate`: checks model files of every kind, perturbation files included.
#include <filesystem>
#include <string>
#include <vector>

namespace habanero::app {

/// Checks one model file of any kind (by its root element) and returns every problem found,
/// empty when it is valid. A mission file's arena is checked too.
std::vector<std::string> validate_model_file(const std::filesystem::path& file);

}  // namespace habanero::app
