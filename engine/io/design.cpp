#include "engine/io/design.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/op/params.hpp"

namespace plushie {

Design parse_design(std::string_view text) {
  if (text.size() > params::kMaxFileBytes) throw InputError("the file is larger than the limit of 64 MiB");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for numbers like 1e400
    // e.what() carries "[json.exception.parse_error.101] parse error at line L, column C: ..."
    std::string what = e.what();
    const auto pos = what.find("] ");
    throw InputError("malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  }
  if (!j.is_object()) throw InputError("the design is not a JSON object");
  params::check_fields(j, {"plushie", "edge_length", "ops", "print"}, "$");
  auto ver = j.find("plushie");
  if (ver == j.end()) throw InputError("$.plushie: missing (the format version, 1)");
  if (!ver->is_number_integer() || ver->get<int64_t>() != 1)
    throw InputError("$.plushie: unsupported format version " + ver->dump() + " (this program reads 1)");
  Design d;
  d.edge_length = params::read_number(j, "edge_length", "$", params::kMinEdgeLength, params::kMaxEdgeLength, 0.0);
  if (auto pr = j.find("print"); pr != j.end()) d.print = *pr;
  auto ops = j.find("ops");
  if (ops == j.end()) throw InputError("$.ops: missing (a list of operations)");
  if (!ops->is_array()) throw InputError("$.ops: not a list");
  if (ops->empty()) throw InputError("$.ops: empty; a design starts with a create operation");
  if (ops->size() > params::kMaxOps)
    throw InputError("$.ops: " + std::to_string(ops->size()) + " operations, more than the limit of " +
                     std::to_string(params::kMaxOps));
  for (size_t i = 0; i < ops->size(); ++i) {
    const auto& op = (*ops)[i];
    const std::string p = "$.ops[" + std::to_string(i) + "]";
    if (!op.is_object()) throw InputError(p + ": not an object");
    auto name = op.find("op");
    if (name == op.end()) throw InputError(p + ".op: missing (the operation's name)");
    if (!name->is_string()) throw InputError(p + ".op: not a string (the operation's name)");
    d.ops.push_back(op);
  }
  return d;
}

Design load_design_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError("cannot read the file (not found or not a file)");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) throw InputError("cannot read the file: " + ec.message());
  if (size > params::kMaxFileBytes) throw InputError("the file is larger than the limit of 64 MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open the file");
  std::ostringstream buf;
  buf << in.rdbuf();
  return parse_design(buf.str());
}

OpReport run_design_op(Model& model, const nlohmann::json& j, size_t index, const OperationRegistry& registry,
                       const RunOptions& options) {
  const std::string name = j.is_object() && j.contains("op") && j["op"].is_string() ? j["op"].get<std::string>() : "?";
  const std::string where = "op " + std::to_string(index) + " (" + name + ")";
  try {
    if (name == "?") throw InputError("not an object with a string \"op\"");
    const std::string path = "$.ops[" + std::to_string(index) + "]";
    OpInput input{j, params::read_view(j, path), path};
    auto op = registry.make(name, input);
    return run_operation(model, *op, options);
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  } catch (const NumericalError& e) {
    throw NumericalError(where + ": " + e.what());
  } catch (const Cancelled&) {
    throw;
  } catch (const std::exception& e) {
    throw std::runtime_error(where + ": internal error: " + e.what());
  }
}

Replay replay_design(const Design& design, const OperationRegistry& registry, const RunOptions& options) {
  Replay r;
  r.model.edge_length = design.edge_length;
  for (size_t i = 0; i < design.ops.size(); ++i) r.reports.push_back(run_design_op(r.model, design.ops[i], i, registry, options));
  return r;
}

std::string design_text(const Design& design) {
  // Field by field so the file reads in the order of docs/design-file.md; numbers round-trip exactly.
  std::string out = "{\n  \"plushie\": 1,\n";
  if (design.edge_length > 0) out += "  \"edge_length\": " + nlohmann::json(design.edge_length).dump() + ",\n";
  out += "  \"ops\": [";
  for (size_t i = 0; i < design.ops.size(); ++i) out += (i ? ",\n    " : "\n    ") + design.ops[i].dump();
  out += "\n  ]";
  if (!design.print.is_null()) out += ",\n  \"print\": " + design.print.dump();
  out += "\n}\n";
  return out;
}

}  // namespace plushie
