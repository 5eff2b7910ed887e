// Every registered operation either commits a complete new document or leaves the old one bit for bit:
// bad input, a numerical failure or a cancellation half-way changes nothing. Generic over the registry,
// so operations that land later are covered without new tests here.
#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <cstdlib>
#include <optional>

#include "engine/core/error.hpp"
#include "engine/io/export.hpp"
#include "engine/op/params.hpp"
#include "engine/op/runner.hpp"
#include "ops/create/create.hpp"
#include "ops/registry.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

// Everything a document holds, as text: any change shows up in the comparison.
std::string snapshot(const Model& m) {
  std::string s = pattern_json(m) + model_obj(m);
  s += std::to_string(m.edge_length) + "/" + std::to_string(m.pattern.next_patch_id) + "/" +
       std::to_string(m.pattern.next_seam_id);
  for (float r : m.mesh.rest) s += std::to_string(r) + ",";
  return s;
}

Model created_document() {
  Model m;
  m.edge_length = 0.8;
  ops::CreateOperation op(test::circle(4.0, 40), View{});
  run_operation(m, op, {});
  return m;
}

// Builds op j from the registry and runs it on doc, as the CLI does.
void run_op(Model& doc, const OperationRegistry& reg, const nlohmann::json& j, const RunOptions& opt = {}) {
  OpInput in{j, params::read_view(j, "$.ops[0]"), "$.ops[0]"};
  auto op = reg.make(j.at("op").get<std::string>(), in);
  run_operation(doc, *op, opt);
}

// Applies one op to doc as the CLI does; returns whether it failed.
bool apply(Model& doc, const OperationRegistry& reg, const nlohmann::json& j, const RunOptions& opt = {}) {
  try {
    run_op(doc, reg, j, opt);
    return false;
  } catch (const InputError&) {
    return true;
  } catch (const NumericalError&) {
    return true;
  } catch (const Cancelled&) {
    return true;
  }
}

// The InputError message that refuses j on doc, or nothing when the op was accepted (or failed otherwise).
std::optional<std::string> refusal(Model& doc, const OperationRegistry& reg, const nlohmann::json& j) {
  try {
    run_op(doc, reg, j);
    return std::nullopt;
  } catch (const InputError& e) {
    return std::string(e.what());
  }
}

// An operation that breaks the simulation on purpose.
class PoisonOperation final : public Operation {
 public:
  std::string_view name() const override { return "poison"; }
  void construct(Model& m) override {
    m = flat_pillow(test::circle(2.0, 30), 0.8);
    m.mesh.x[5] = std::numeric_limits<float>::infinity();
  }
  FitStatus fit(Model&) override {
    FitStatus s;
    s.done = s.converged = true;
    return s;
  }
};

// An operation whose fit moves the pattern and forgets to update the rest lengths.
class ForgetfulOperation final : public Operation {
 public:
  std::string_view name() const override { return "forgetful"; }
  void construct(Model& m) override {
    m = flat_pillow(test::circle(2.0, 30), 0.5);
  }
  FitStatus fit(Model& m) override {
    for (auto& p : m.pattern.patches)
      for (int32_t i = 0; i < p.num_vertices(); ++i) p.set_uv(i, 1.1 * p.uv(i));
    FitStatus s;
    s.done = s.converged = true;
    return s;
  }
};

// An operation whose first fit asks the engine to settle, and whose work while settling reads the pattern
// (or fails, when told to).
class SettlingOperation final : public Operation {
 public:
  explicit SettlingOperation(bool fail) : fail_(fail) {}
  std::string_view name() const override { return "settling"; }
  void construct(Model& m) override { m = flat_pillow(test::circle(3.0, 30), 0.5); }
  FitStatus fit(Model& m) override {
    ++fits;
    FitStatus s;
    if (fits == 1) {
      s.settle = true;
      uv_before = m.pattern.patches[0].all_uv();
    } else {
      s.done = s.converged = true;
      uv_after = m.pattern.patches[0].all_uv();
    }
    return s;
  }
  void while_settling(const Pattern& pattern) override {
    worked_after_fit = fits;
    triangles_seen = pattern.patches[0].num_triangles();
    if (fail_) throw InputError("while settling: on purpose");
  }
  int fits = 0, worked_after_fit = 0, triangles_seen = 0;
  std::vector<Eigen::Vector2d> uv_before, uv_after;

 private:
  bool fail_;
};

}  // namespace

TEST_CASE("a fit that asks to settle gets its work done beside the solver, and then fits again" * doctest::test_suite("concurrent")) {
  Model doc;
  doc.edge_length = 0.5;
  SettlingOperation op(false);
  int64_t cycles_at_first_fit = -1, cycles_last = 0;
  RunOptions opt;
  opt.on_shape = [&](const Model&, const RunProgress& p) {
    if (op.fits == 1 && cycles_at_first_fit < 0) cycles_at_first_fit = cycles_last;
    cycles_last = p.cycles;
  };
  const OpReport rep = run_operation(doc, op, opt);
  CHECK(rep.converged);
  CHECK(op.fits == 2);
  CHECK(op.worked_after_fit == 1);
  CHECK(op.triangles_seen > 0);
  CHECK(op.uv_after == op.uv_before);            // the pattern stayed
  CHECK(rep.cycles > cycles_at_first_fit);       // the solver went on from the first fit's equilibrium
}

TEST_CASE("work while settling that fails leaves the document as it was" * doctest::test_suite("concurrent")) {
  Model doc;
  doc.edge_length = 0.5;
  const std::string before = snapshot(doc);
  SettlingOperation op(true);
  CHECK_THROWS_WITH_AS(run_operation(doc, op, {}), doctest::Contains("on purpose"), InputError);
  CHECK(op.worked_after_fit == 1);
  CHECK(snapshot(doc) == before);
}

TEST_CASE("every registered operation refuses its own table of bad inputs, and the document stays bit for bit" *
          doctest::test_suite("concurrent")) {
  const OperationRegistry reg = ops::default_registry();
  REQUIRE(!reg.entries().empty());
  const Model empty, created = created_document();
  // Inputs no operation may take: no fields at all, a field no operation knows.
  const std::vector<Refusal> any = {{Refusal::On::EmptyCanvas, "{}", ""},
                                    {Refusal::On::Model, "{}", ""},
                                    {Refusal::On::Model, R"({"bogus-field": 1})", ""}};
  for (const auto& entry : reg.entries()) {
    CAPTURE(entry.name);
    REQUIRE_MESSAGE(!entry.refusals.empty(), entry.name << " registers no inputs it must refuse");
    std::vector<Refusal> table = any;
    table.insert(table.end(), entry.refusals.begin(), entry.refusals.end());
    for (const Refusal& r : table) {
      nlohmann::json j = nlohmann::json::parse(r.fields);
      j["op"] = entry.name;
      const bool on_model = r.on == Refusal::On::Model;
      const std::string where = on_model ? "on a model" : "on an empty canvas";
      Model doc = on_model ? created : empty;
      const std::string before = snapshot(doc);
      const std::optional<std::string> why = refusal(doc, reg, j);
      CHECK_MESSAGE(why.has_value(), entry.name << " accepted " << j.dump() << " " << where);
      if (why) {
        CHECK_MESSAGE(why->find(r.says) != std::string::npos,
                      entry.name << " refused " << j.dump() << " with \"" << *why << "\", which does not say \"" << r.says << "\"");
      }
      CHECK(snapshot(doc) == before);
    }
  }
}

TEST_CASE("an operation cancelled half-way changes nothing" * doctest::test_suite("concurrent")) {
  const OperationRegistry reg = ops::default_registry();
  Model doc;
  doc.edge_length = 0.5;
  const std::string before = snapshot(doc);
  std::atomic<bool> cancel{false};
  RunOptions opt;
  opt.cancel = &cancel;
  opt.on_shape = [&](const Model&, const RunProgress& p) {
    if (p.cycles >= 20) cancel = true;  // ADMM: about a tenth of its solve
  };
  nlohmann::json j = {{"op", "create"}, {"stroke", nlohmann::json::array()}};
  for (const auto& p : test::circle(3.0, 30)) j["stroke"].push_back({p.x(), p.y()});
  CHECK(apply(doc, reg, j, opt));
  CHECK(snapshot(doc) == before);
}

TEST_CASE("a simulation that goes non-finite is rolled back with an error that says so" * doctest::test_suite("concurrent")) {
  Model doc;
  doc.edge_length = 0.8;
  const std::string before = snapshot(doc);
  PoisonOperation poison;
  CHECK_THROWS_WITH_AS(run_operation(doc, poison, {}), doctest::Contains("non-finite"), NumericalError);
  CHECK(snapshot(doc) == before);
}

TEST_CASE("the runner checks the model's invariants after every step when asked, and rolls a broken one back") {
  Model doc;
  const std::string before = snapshot(doc);
  ForgetfulOperation forgetful;
  RunOptions checked;
  checked.check_invariants = true;
  CHECK_THROWS_WITH_AS(run_operation(doc, forgetful, checked),
                       doctest::Contains("forgetful: after fit, the model breaks an invariant: 3D edge"), std::logic_error);
  CHECK(snapshot(doc) == before);
  if (!RunOptions::kCheckInvariantsByDefault && !std::getenv("PLUSHIE_CHECK_INVARIANTS")) {
    RunOptions unchecked;
    unchecked.check_invariants = false;
    CHECK(run_operation(doc, forgetful, unchecked).converged);  // release builds trust the operation
  }
}

TEST_CASE("a tiny model drawn far from the world origin keeps its precision") {
  // 1 mm across, 50 m away: world floats would have 4 um spacing there, a sixtieth of an edge.
  Model m;
  ops::CreateOperation op(test::circle(0.05, 50, {5000.0, -3000.0}), View{});
  const OpReport rep = run_operation(m, op, {});
  CHECK(rep.converged);
  CHECK(rep.error_mean < 0.01 * 0.1);
  CHECK(m.mesh.max_stretch() <= 0.031);
  CHECK(m.world(0).x() == doctest::Approx(5000.0).epsilon(1e-4));
}

TEST_CASE("microscopic and enormous models stay finite and valid") {
  for (double r : {0.05, 500.0}) {  // 1 mm and 10 m across
    CAPTURE(r);
    Model m;
    ops::CreateOperation op(test::circle(r, 50), View{});
    const OpReport rep = run_operation(m, op, {});
    CHECK(rep.converged);
    CHECK(m.mesh.all_finite());
    CHECK(m.mesh.max_stretch() <= 0.031);
    CHECK(m.validity_problem() == "");
    CHECK(rep.error_mean < 0.01 * 2 * r);
  }
}
