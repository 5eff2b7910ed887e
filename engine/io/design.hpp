#pragma once
// The design file (docs/interface.md, the outside contract):
//   {"plushie": 1, "edge_length": cm (optional), "ops": [ {...}, ... ], "print": {...} (optional),
//    "textures": [ {"patch": id, "image": path}, ... ] (optional)}.
// parse_design checks the envelope; each op's own fields are checked by its plugin when it is built.
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/op/operation.hpp"
#include "engine/op/runner.hpp"

namespace plushie {

struct Design {
  double edge_length = 0.0;  // 0: chosen by the first op
  std::vector<nlohmann::json> ops;
  nlohmann::json print;  // the printable pattern's options (engine/print reads them); null when absent
  // An image per patch id (the designer's textures, docs/design-file.md "textures"): the path as the
  // file has it, relative to the design file's folder unless absolute. Replaying ignores it.
  std::map<int32_t, std::string> textures;
};

// Throws InputError with a JSON path (or the parser's line and column) for anything malformed.
Design parse_design(std::string_view text);
// Reads the file (at most params::kMaxFileBytes) and parses it.
Design load_design_file(const std::string& path);

struct Replay {
  Model model;
  std::vector<OpReport> reports;
};

// Builds op number `index` of a design from its JSON object and runs it on the model (the one path for
// the CLI's replay and the designer's live operations). Errors are InputError("op I (NAME): what").
OpReport run_design_op(Model& model, const nlohmann::json& op, size_t index, const OperationRegistry& registry,
                       const RunOptions& options);
// The design file's text (parse_design reads it back to the same Design).
std::string design_text(const Design& design);
// Builds every op (a bad name or field fails before anything runs), then runs them in order. Errors are
// InputError("op I (NAME): what") with I the 0-based index.
Replay replay_design(const Design& design, const OperationRegistry& registry, const RunOptions& options);

}  // namespace plushie
