#pragma once
// The operation plugin interface. An operation turns one user input (a stroke, a pick, a drag) into a new
// pattern. The engine drives every operation the same way (engine/op/runner.cpp):
//
//   construct(model)  -> simulate to equilibrium -> fit(model) -> simulate -> fit -> ... until fit says done
//
// construct builds or edits patches and seams and sets the 3D positions, then calls model.compile();
// fit makes one adjustment of the pattern geometry so that the next equilibrium is closer to what the
// user drew, then calls model.update_rest_lengths(); a step whose triangles cannot follow the move may
// instead mesh the patches afresh (new topology, positions carried over) and call model.compile(): the
// solver's next reset sees the new topology and factors it. Operations that need no fitting (seam
// insertion, say) return done from their first fit. A fit may also leave the model as it is and ask the
// engine to settle the equilibrium further (FitStatus::settle) while while_settling() prepares the next
// step on another core from the pattern alone; fit is then called again.
//
// Plugins live in ops/<name>/ and register themselves in a generated list (ops/CMakeLists.txt); nothing
// in engine/ names a plugin. docs/adding-an-operation.md walks through ops/create.
#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/model.hpp"
#include "engine/core/view.hpp"

namespace plushie {

// What an operation is built from: its JSON object in the design file (already checked to be an object
// with "op" naming it) and the view it was drawn in.
struct OpInput {
  const nlohmann::json& params;
  View view;
  std::string path;  // JSON path of params in the design file, for error messages ("$.ops[2]")
};

struct FitStatus {
  bool done = false;        // stop iterating after this step
  bool converged = false;   // the goal was reached (false: gave up, see note)
  double error_mean = 0.0;  // fit error to the op's input, cm
  double error_max = 0.0;
  // The same model's gap to the user's input as given, where the fit aims at a cleaned version of it
  // (create: the stroke before its jitter is low-passed); negative where the op has none.
  double input_error_mean = -1.0, input_error_max = -1.0;
  std::string note;         // why it gave up, or what the user should know
  // The model is unchanged: the engine carries this equilibrium on (Solver::settle) while the operation's
  // while_settling() runs beside it, then calls fit again.
  bool settle = false;
  // This call only put a finer mesh in place of the fitted coarse one (create's refinement): it moved no
  // outline, so it is not counted as a fit iteration.
  bool refined = false;
};

class Operation {
 public:
  virtual ~Operation() = default;
  virtual std::string_view name() const = 0;
  // Throws InputError when the input does not fit the model (e.g. a cut stroke that misses it).
  virtual void construct(Model& model) = 0;
  virtual FitStatus fit(Model& model) = 0;
  // After a fit that asked to settle: runs on another core while the solver moves the model's 3D positions,
  // so it may read the pattern only. Create meshes its fine level here (docs/ops/create.md).
  virtual void while_settling(const Pattern& /*pattern*/) {}
};

// Builds an operation from its input; throws InputError naming the bad field.
using OperationFactory = std::function<std::unique_ptr<Operation>(const OpInput&)>;

// An input the operation must refuse with an InputError, leaving the document as it was: what a plugin
// registers so that the transactions test (tests/engine/transactions.cpp) holds it to it. The documents
// are an empty canvas, and the model that creating a circle of radius 4 cm about the origin in the front
// view makes at edge length 0.8 cm (a pillow fitted to that circle, about 8 cm across).
struct Refusal {
  enum class On { EmptyCanvas, Model };
  On on = On::Model;
  std::string fields;  // the op's JSON object without "op", as text
  std::string says;    // a fragment of the error message
};

class OperationRegistry {
 public:
  // Every operation names the inputs it must refuse (at least one; std::logic_error otherwise).
  void add(std::string name, std::string summary, OperationFactory factory, std::vector<Refusal> refusals);
  bool contains(std::string_view name) const;
  std::unique_ptr<Operation> make(std::string_view name, const OpInput& input) const;
  struct Entry {
    std::string name, summary;
    OperationFactory factory;
    std::vector<Refusal> refusals;
  };
  const std::vector<Entry>& entries() const { return entries_; }

 private:
  std::vector<Entry> entries_;
};

}  // namespace plushie
