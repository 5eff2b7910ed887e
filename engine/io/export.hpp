#pragma once
// The outputs of the outside contract (docs/interface.md): model.obj, pattern.json, report.json (pattern.svg
// and the other printable outputs come from engine/print). Each is produced as a string first; write_outputs then writes them beside their final names and renames them into place, so a
// failure never leaves a half-written file in the output folder.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/op/runner.hpp"

namespace plushie {

std::string model_obj(const Model& model);
std::string pattern_json(const Model& model);
std::string report_json(const Model& model, const std::vector<OpReport>& reports);

// Writes every (name, content) into dir atomically per file: to a temporary file in dir, then renamed.
// Throws std::runtime_error (and removes its temporaries) when a write fails.
void write_files_atomically(const std::filesystem::path& dir,
                            const std::vector<std::pair<std::string, std::string>>& files);
// model.obj, pattern.json, report.json and `more` (name, content), all or none.
void write_outputs(const std::filesystem::path& dir, const Model& model, const std::vector<OpReport>& reports,
                   std::vector<std::pair<std::string, std::string>> more = {});

}  // namespace plushie
