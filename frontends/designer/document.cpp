#include "frontends/designer/document.hpp"

#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "engine/core/error.hpp"

namespace plushie::designer {

void Document::commit(nlohmann::json op, Model model, OpReport report) {
  push_undo();
  state_.design.ops.push_back(std::move(op));
  state_.model = std::make_shared<const Model>(std::move(model));
  state_.reports.push_back(std::move(report));
  ++revision_;
  dirty = true;
}

void Document::set_print(nlohmann::json print) {
  push_undo();
  state_.design.print = std::move(print);
  ++revision_;
  dirty = true;
}

void Document::set_texture(int32_t patch, const std::string& image) {
  auto& textures = state_.design.textures;
  const auto it = textures.find(patch);
  if (image.empty() ? it == textures.end() : it != textures.end() && it->second == image) return;  // no change
  push_undo();
  if (image.empty()) textures.erase(patch);
  else textures[patch] = image;
  ++revision_;
  dirty = true;
}

void Document::push_undo() {
  undo_.push_back(state_);
  redo_.clear();
  // Oldest first, the models shared by neighbouring states counted once.
  auto held = [&] {
    size_t bytes = 0;
    const Model* last = nullptr;
    for (const DocState& st : undo_) {
      if (st.model.get() != last) bytes += approx_bytes(*st.model);
      last = st.model.get();
    }
    return bytes;
  };
  size_t bytes = held();
  size_t drop = 0;
  while (undo_.size() - drop > 1 && bytes > history_budget) {
    if (undo_[drop].model != undo_[drop + 1].model) bytes -= approx_bytes(*undo_[drop].model);
    ++drop;
  }
  undo_.erase(undo_.begin(), undo_.begin() + static_cast<std::ptrdiff_t>(drop));
}

size_t approx_bytes(const Model& model) {
  const SimMesh& m = model.mesh;
  auto b = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  size_t bytes = b(m.x) + b(m.y) + b(m.z) + b(m.tri) + b(m.edge_v0) + b(m.edge_v1) + b(m.edge_f0) + b(m.edge_f1) +
                 b(m.rest) + b(m.vf_offset) + b(m.vf_face) + b(m.ve_offset) + b(m.ve_edge) + b(m.color_offset) +
                 b(m.color_vertex) + b(m.pinned) + b(m.seam) + b(m.face_origin);
  // OpenMesh: per vertex its point (3 doubles), halfedge handle and 3D vertex; per halfedge four handles;
  // per edge and face a few bytes of status and a handle; and the compiled rest sources, about one per edge.
  for (const Patch& p : model.pattern.patches) {
    const PatchMesh& pm = p.mesh();
    bytes += pm.n_vertices() * 40 + pm.n_halfedges() * 16 + pm.n_edges() * 8 + pm.n_faces() * 8;
  }
  return bytes + static_cast<size_t>(m.num_edges()) * 24;
}

bool Document::undo() {
  if (undo_.empty()) return false;
  redo_.push_back(std::move(state_));
  state_ = std::move(undo_.back());
  undo_.pop_back();
  ++revision_;
  dirty = true;
  return true;
}

bool Document::redo() {
  if (redo_.empty()) return false;
  undo_.push_back(std::move(state_));
  state_ = std::move(redo_.back());
  redo_.pop_back();
  ++revision_;
  dirty = true;
  return true;
}

void Document::set_edge_length(double cm) {
  state_.design.edge_length = cm;
  if (state_.model->edge_length == cm) return;
  auto changed = std::make_shared<Model>(*state_.model);  // the history's states keep theirs
  changed->edge_length = cm;
  state_.model = std::move(changed);
}

void Document::replace(DocState state) {
  state_ = std::move(state);
  undo_.clear();
  redo_.clear();
  ++revision_;
  dirty = false;
}

namespace {

void write_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path.string() + ": cannot write (" + tmp.string() + ")");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error(path.string() + ": write failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(path.string() + ": cannot replace the file");
  }
}

// The folder a design file's relative image paths start from.
std::filesystem::path folder_of(const std::filesystem::path& design_path) {
  std::error_code ec;
  const auto abs = std::filesystem::absolute(design_path, ec);
  return (ec ? design_path : abs).parent_path();
}

}  // namespace

void Document::save(const std::filesystem::path& p) const {
  if (empty()) throw std::runtime_error(p.string() + ": nothing to save yet (draw a model first)");
  Design design = state_.design;
  const auto folder = folder_of(p);
  for (auto& [id, image] : design.textures) {
    const std::filesystem::path img(image);
    if (!img.is_absolute()) continue;
    const auto rel = img.lexically_relative(folder);
    if (!rel.empty()) image = rel.string();
  }
  write_atomically(p, design_text(design));
}

DocState open_design(const std::filesystem::path& path, const OperationRegistry& registry, const RunOptions& options) {
  try {
    Design d = load_design_file(path.string());
    const auto folder = folder_of(path);
    for (auto& [id, image] : d.textures)
      if (const std::filesystem::path img(image); img.is_relative()) image = (folder / img).lexically_normal().string();
    Replay r = replay_design(d, registry, options);
    return {d, std::make_shared<const Model>(std::move(r.model)), std::move(r.reports)};
  } catch (const InputError& e) {
    throw InputError(path.filename().string() + ": " + e.what());
  } catch (const NumericalError& e) {
    throw NumericalError(path.filename().string() + ": " + e.what());
  }
}

std::filesystem::path default_recovery_path() {
  if (const char* x = std::getenv("XDG_STATE_HOME"); x && *x) return std::filesystem::path(x) / "plushie" / "recovery.json";
  if (const char* h = std::getenv("HOME"); h && *h)
    return std::filesystem::path(h) / ".local" / "state" / "plushie" / "recovery.json";
  return std::filesystem::temp_directory_path() / "plushie-recovery.json";
}

void write_recovery(const Document& doc, const std::filesystem::path& path) {
  if (doc.empty()) {
    clear_recovery(path);
    return;
  }
  std::error_code ec;
  std::filesystem::create_directories(path.parent_path(), ec);
  write_atomically(path, design_text(doc.state().design));
}

void clear_recovery(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::remove(path, ec);
}

}  // namespace plushie::designer
