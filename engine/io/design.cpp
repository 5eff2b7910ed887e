#include "engine/io/design.hpp"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/op/params.hpp"

namespace plushie {

namespace {

constexpr size_t kMaxTextures = 10000;
constexpr size_t kMaxImagePath = 4096;

std::map<int32_t, std::string> read_textures(const nlohmann::json& j) {
  if (!j.is_array()) throw InputError("$.textures: not a list");
  if (j.size() > kMaxTextures)
    throw InputError("$.textures: more than " + std::to_string(kMaxTextures) + " entries");
  std::map<int32_t, std::string> out;
  for (size_t k = 0; k < j.size(); ++k) {
    const auto& e = j[k];
    const std::string p = "$.textures[" + std::to_string(k) + "]";
    if (!e.is_object()) throw InputError(p + ": not an object");
    params::check_fields(e, {"patch", "image"}, p);
    if (!e.contains("patch") || !e["patch"].is_number_integer()) throw InputError(p + ".patch: missing or not a patch id");
    const auto id = static_cast<int32_t>(params::read_number(e, "patch", p, 0, 1e6, 0));
    if (!e.contains("image") || !e["image"].is_string()) throw InputError(p + ".image: missing or not a file name");
    std::string image = e["image"].get<std::string>();
    if (image.empty()) throw InputError(p + ".image: empty (a piece without an image has no entry)");
    if (image.size() > kMaxImagePath) throw InputError(p + ".image: longer than " + std::to_string(kMaxImagePath) + " characters");
    if (image.find('\0') != std::string::npos) throw InputError(p + ".image: contains a NUL character");
    if (!out.emplace(id, std::move(image)).second)
      throw InputError(p + ".patch: patch " + std::to_string(id) + " has two images");
  }
  return out;
}

}  // namespace

Design parse_design(std::string_view text) {
  if (text.size() > params::kMaxFileBytes) throw InputError("the file is larger than the limit of 64 MiB");
  nlohmann::json j;
  // A key given twice in one object would silently keep its last value: refuse it instead. The keys
  // seen so far, per open object.
  std::vector<std::set<std::string>> keys;
  std::string duplicate;
  const nlohmann::json::parser_callback_t watch = [&](int, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    if (event == Event::object_start) keys.emplace_back();
    else if (event == Event::object_end && !keys.empty()) keys.pop_back();
    else if (event == Event::key && !keys.empty() && duplicate.empty()) {
      const std::string& k = parsed.get_ref<const std::string&>();
      if (!keys.back().insert(k).second) duplicate = k;
    }
    return true;
  };
  try {
    j = nlohmann::json::parse(text.begin(), text.end(), watch);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for numbers like 1e400
    // e.what() carries "[json.exception.parse_error.101] parse error at line L, column C: ..."
    std::string what = e.what();
    const auto pos = what.find("] ");
    throw InputError("malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  }
  if (!duplicate.empty())
    throw InputError("the field \"" + params::printable_name(duplicate) + "\" is given twice in one object");
  if (!j.is_object()) throw InputError("the design is not a JSON object");
  params::check_fields(j, {"plushie", "edge_length", "ops", "print", "textures"}, "$");
  auto ver = j.find("plushie");
  if (ver == j.end()) throw InputError("$.plushie: missing (the format version, 1)");
  if (!ver->is_number() || ver->get<double>() != 1.0)  // 1 or 1.0
    throw InputError("$.plushie: unsupported format version " + ver->dump() + " (this program reads 1)");
  Design d;
  d.edge_length = params::read_number(j, "edge_length", "$", params::kMinEdgeLength, params::kMaxEdgeLength, 0.0);
  if (auto pr = j.find("print"); pr != j.end()) d.print = *pr;
  if (auto tx = j.find("textures"); tx != j.end()) d.textures = read_textures(*tx);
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

namespace {

// Runs fn with the errors of op `index` prefixed by where they come from: "op I (NAME): what".
template <class Fn>
auto in_op_context(const nlohmann::json& j, size_t index, Fn&& fn) {
  const std::string name = j.is_object() && j.contains("op") && j["op"].is_string() ? j["op"].get<std::string>() : "?";
  const std::string where = "op " + std::to_string(index) + " (" + params::printable_name(name) + ")";
  try {
    if (name == "?") throw InputError("not an object with a string \"op\"");
    return fn(name);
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

std::unique_ptr<Operation> make_design_op(const nlohmann::json& j, size_t index, const OperationRegistry& registry,
                                          const std::string& name) {
  const std::string path = "$.ops[" + std::to_string(index) + "]";
  OpInput input{j, params::read_view(j, path), path};
  return registry.make(name, input);
}

}  // namespace

OpReport run_design_op(Model& model, const nlohmann::json& j, size_t index, const OperationRegistry& registry,
                       const RunOptions& options) {
  return in_op_context(j, index, [&](const std::string& name) {
    const auto op = make_design_op(j, index, registry, name);
    return run_operation(model, *op, options);
  });
}

Replay replay_design(const Design& design, const OperationRegistry& registry, const RunOptions& options) {
  // Every op is built (its name and fields read) before the first one runs: a mistake in the last op
  // is reported at once, not after minutes of fitting the first.
  std::vector<std::unique_ptr<Operation>> ops;
  for (size_t i = 0; i < design.ops.size(); ++i)
    ops.push_back(in_op_context(design.ops[i], i, [&](const std::string& name) {
      return make_design_op(design.ops[i], i, registry, name);
    }));
  Replay r;
  r.model.edge_length = design.edge_length;
  for (size_t i = 0; i < design.ops.size(); ++i)
    r.reports.push_back(in_op_context(design.ops[i], i, [&](const std::string&) {
      return run_operation(r.model, *ops[i], options);
    }));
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
  if (!design.textures.empty()) {
    out += ",\n  \"textures\": [";
    bool first = true;
    for (const auto& [id, image] : design.textures) {
      out += (first ? "\n    " : ",\n    ") + nlohmann::json{{"patch", id}, {"image", image}}.dump();
      first = false;
    }
    out += "\n  ]";
  }
  out += "\n}\n";
  return out;
}

}  // namespace plushie
