#pragma once
// The designer's document: the design (the same file format as the CLI's, so a design made in the
// window replays with `plushie run`), the model it gives, and the history for undo and redo. Every
// change is a whole state (design, model, reports), so undo never recomputes and a failed operation
// never touches the document: the session commits only finished, successful results.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/io/design.hpp"
#include "engine/op/runner.hpp"

namespace plushie::designer {

struct DocState {
  Design design;
  // Shared by the states of the history that did not change it (a texture, the print options): a fine
  // model is tens of megabytes, which each undo step would otherwise copy.
  std::shared_ptr<const Model> model = std::make_shared<const Model>();
  std::vector<OpReport> reports;
};

class Document {
 public:
  const DocState& state() const { return state_; }
  const Model& model() const { return *state_.model; }
  bool empty() const { return state_.design.ops.empty(); }
  uint64_t revision() const { return revision_; }  // changes with every commit, undo, redo or replace

  // A finished operation: its JSON (appended to the design) and the model and report it gave.
  void commit(nlohmann::json op, Model model, OpReport report);
  // The design's printable-pattern options (its "print" object, docs/design-file.md), as an undoable
  // change; the caller has checked them.
  void set_print(nlohmann::json print);
  // Puts an image on a patch (an absolute path), or takes it off (empty), as an undoable change saved
  // in the design file ("textures", docs/design-file.md).
  void set_texture(int32_t patch, const std::string& image);
  bool can_undo() const { return !undo_.empty(); }
  bool can_redo() const { return !redo_.empty(); }
  bool undo();
  bool redo();
  // The cloth's target edge length for the model the first operation makes (0: that operation picks one
  // for about 1,500 vertices); written to the design file, so `plushie run` uses the same.
  void set_edge_length(double cm);
  // Replaces everything (open, recovery); clears the history.
  void replace(DocState state);

  // Writes the design file beside `path` and renames it into place, the textures' paths relative to
  // its folder. Throws std::runtime_error naming the path; the file on disk is then as it was.
  void save(const std::filesystem::path& path) const;

  std::filesystem::path path;  // where save writes by default; empty until saved or opened
  bool dirty = false;          // changed since the last save or open
  // The undo history keeps its oldest steps only while the models it holds (each counted once) stay
  // under this many bytes; the step before the current one is always kept.
  size_t history_budget = size_t(2) << 30;
  size_t undo_depth() const { return undo_.size(); }

 private:
  void push_undo();
  DocState state_;
  std::vector<DocState> undo_, redo_;
  uint64_t revision_ = 0;
};

// About how many bytes a model holds (its mesh's arrays and its pattern's patches), for the history's budget.
size_t approx_bytes(const Model& model);

// Loads a design file and replays it; the textures' relative paths become absolute (from the file's
// folder). Throws InputError (with the file's name) or NumericalError.
DocState open_design(const std::filesystem::path& path, const OperationRegistry& registry, const RunOptions& options);

// The recovery file: the design written after every change, removed on a clean exit, offered at the
// next start when it is still there (the program stopped without a clean exit).
std::filesystem::path default_recovery_path();
void write_recovery(const Document& doc, const std::filesystem::path& path);
void clear_recovery(const std::filesystem::path& path);

}  // namespace plushie::designer
