// The designer's logic without a window: gestures, camera, document history, the worker session, the
// input mapping and recorded replays.
#include <doctest/doctest.h>

#include <fstream>
#include <set>
#include <thread>

#include "engine/core/error.hpp"
#include "engine/io/design.hpp"
#include "frontends/designer/controller.hpp"
#include "frontends/designer/file_browser.hpp"
#include "frontends/designer/pages.hpp"
#include "frontends/designer/piece_fill.hpp"
#include "frontends/designer/replay.hpp"
#include "ops/registry.hpp"
#include "support/fixtures.hpp"

using namespace plushie;
using namespace plushie::designer;

namespace {

// A 6 cm circle created through the session (what the session tests edit).
void create_circle(Session& session) {
  nlohmann::json create = {{"op", "create"}, {"stroke", nlohmann::json::array()}};
  for (const auto& p : test::circle(6.0, 48)) create["stroke"].push_back({p.x(), p.y()});
  session.submit(create);
  session.wait_idle();
}

std::vector<Eigen::Vector2d> screen_circle(double cx, double cy, double r, int n, double open_deg = 0) {
  std::vector<Eigen::Vector2d> s;
  for (int i = 0; i <= n; ++i) {
    const double a = (2 * std::numbers::pi - open_deg * std::numbers::pi / 180) * i / n;
    s.emplace_back(cx + r * std::cos(a), cy + r * std::sin(a));
  }
  return s;
}

std::vector<Eigen::Vector2d> line(Eigen::Vector2d a, Eigen::Vector2d b, int n) {
  std::vector<Eigen::Vector2d> s;
  for (int i = 0; i <= n; ++i) s.push_back(a + (b - a) * (double(i) / n));
  return s;
}

}  // namespace

TEST_CASE("strokes are classified by where they start and end, as in the paper") {
  const auto closed = screen_circle(100, 100, 50, 40);
  CHECK(classify_stroke(closed, std::vector<bool>(closed.size(), false), true).kind == GestureKind::Create);
  const auto open = screen_circle(100, 100, 50, 40, 120);  // a third of the outline missing
  const Gesture g = classify_stroke(open, std::vector<bool>(open.size(), false), true);
  CHECK(g.kind == GestureKind::None);
  CHECK(g.why.find("closed") != std::string::npos);

  const auto across = line({0, 0}, {200, 0}, 20);
  std::vector<bool> on(across.size(), false);
  for (size_t i = 5; i < 15; ++i) on[i] = true;
  CHECK(classify_stroke(across, on, false).kind == GestureKind::Cut);
  std::vector<bool> ends_on(across.size(), true);
  CHECK(classify_stroke(across, ends_on, false).kind == GestureKind::Part);
  std::vector<bool> half(across.size(), false);
  for (size_t i = 10; i < half.size(); ++i) half[i] = true;
  CHECK(classify_stroke(across, half, false).kind == GestureKind::None);
  CHECK(classify_stroke(across, std::vector<bool>(across.size(), false), false).kind == GestureKind::None);
  CHECK(classify_stroke(line({0, 0}, {3, 0}, 3), std::vector<bool>(4, false), true).kind == GestureKind::None);

  CHECK(distance_to_polylines({5, 3}, {{{0, 0}, {10, 0}}}) == doctest::Approx(3.0));
  CHECK(std::isinf(distance_to_polylines({5, 3}, {})));
}

TEST_CASE("the camera maps screen pixels to the view plane and back, and zooms about the cursor") {
  Camera cam;
  cam.view.yaw_deg = 30;
  cam.view.pitch_deg = 20;
  cam.center = {1.5, -2.0};
  const Viewport vp{10, 40, 800, 600};
  const Eigen::Vector2d px(123, 456);
  const Eigen::Vector2d xy = cam.to_view_plane(px, vp);
  CHECK((cam.view_plane_to_screen(xy, vp) - px).norm() < 1e-9);
  // A world point on the view plane projects back to the same pixel.
  CHECK((cam.project(cam.view.to_world(xy.x(), xy.y(), 3.0), vp) - px).norm() < 1e-9);
  // The GL matrix agrees with project(): clip (-1..1) of the viewport.
  const Eigen::Vector3d w = cam.view.to_world(xy.x(), xy.y(), 0.0);
  const Eigen::Vector4f c = cam.clip_matrix(vp) * Eigen::Vector4f(float(w.x()), float(w.y()), float(w.z()), 1.0f);
  CHECK(vp.x + (c.x() + 1) * 0.5 * vp.width == doctest::Approx(px.x()).epsilon(1e-4));
  CHECK(vp.y + (1 - c.y()) * 0.5 * vp.height == doctest::Approx(px.y()).epsilon(1e-4));
  cam.zoom(1.7, px, vp);
  CHECK((cam.to_view_plane(px, vp) - xy).norm() < 1e-9);
  cam.orbit(0, 1000);
  CHECK(cam.view.pitch_deg == doctest::Approx(89.0));
}

TEST_CASE("the document's undo and redo restore whole states, and save writes a design that replays") {
  test::TempDir dir;
  const OperationRegistry registry = ops::default_registry();
  Document doc;
  CHECK(doc.empty());
  CHECK_THROWS_AS(doc.save(dir.path / "empty.json"), std::runtime_error);
  CHECK_FALSE(std::filesystem::exists(dir.path / "empty.json"));

  nlohmann::json op = {{"op", "create"}, {"stroke", nlohmann::json::array()}};
  for (const auto& p : test::circle(6.0, 48)) op["stroke"].push_back({p.x(), p.y()});
  Model m;
  m.edge_length = 0.9;
  const OpReport rep = run_design_op(m, op, 0, registry, {});
  doc.commit(op, m, rep);
  CHECK_FALSE(doc.empty());
  CHECK(doc.can_undo());
  const auto r1 = doc.revision();
  CHECK(doc.undo());
  CHECK(doc.empty());
  CHECK(doc.model().mesh.num_vertices() == 0);
  CHECK_FALSE(doc.undo());
  CHECK(doc.redo());
  CHECK(doc.revision() > r1);
  CHECK(doc.model().mesh.x == m.mesh.x);
  CHECK_FALSE(doc.redo());

  // Print options (the pages' manual positions) are an undoable change written with the design.
  const nlohmann::json print = {{"positions", {{{"patch", 0}, {"page", 0}, {"x", 2.0}, {"y", 3.0}, {"rotate", 0}}}}};
  doc.set_print(print);
  CHECK(doc.state().design.print == print);
  CHECK(doc.undo());
  CHECK(doc.state().design.print.is_null());
  CHECK(doc.redo());
  const auto file = dir.path / "pillow.json";
  doc.save(file);
  const Design back = load_design_file(file.string());
  REQUIRE(back.ops.size() == 1);
  CHECK(back.ops[0] == op);  // numbers round-trip exactly
  CHECK(back.print == print);
  // An image on a piece is an undoable change too, kept absolute in memory, written relative to the
  // design file's folder, and absolute again after opening it (from wherever the program runs).
  const int32_t front = doc.model().pattern.patches[0].id;
  const auto image = (dir.path / "fabrics" / "gingham.png").string();
  const Model* shown = &doc.model();
  doc.set_texture(front, image);
  CHECK(doc.state().design.textures.at(front) == image);
  CHECK(&doc.model() == shown);  // a change that leaves the model shares it with the history, not a copy
  CHECK(doc.undo());
  CHECK(&doc.model() == shown);
  CHECK(doc.state().design.textures.empty());
  CHECK(doc.state().design.print == print);  // undo took back the texture only
  CHECK(doc.redo());
  const auto r2 = doc.revision();
  doc.set_texture(front, image);  // the same image again: no change, nothing to undo
  CHECK(doc.revision() == r2);
  doc.save(file);
  CHECK(load_design_file(file.string()).textures.at(front) == "fabrics/gingham.png");
  std::filesystem::create_directories(dir.path / "elsewhere");
  doc.save(dir.path / "elsewhere" / "copy.json");
  CHECK(load_design_file((dir.path / "elsewhere" / "copy.json").string()).textures.at(front) == "../fabrics/gingham.png");
  const DocState opened = open_design(dir.path / "elsewhere" / "copy.json", registry, {});
  CHECK(opened.design.textures.at(front) == image);
  doc.set_texture(front, "");
  CHECK(doc.state().design.textures.empty());
  CHECK(doc.undo());
  // A failed save (no such folder) leaves nothing behind and throws with the path.
  CHECK_THROWS_WITH_AS(doc.save(dir.path / "missing" / "x.json"), doctest::Contains("x.json"), std::runtime_error);
  // Opening a bad file throws with its name and leaves the document as it was.
  std::ofstream(dir.path / "bad.json") << R"({"plushie": 1, "ops": [{"op": "create", "stroke": [[0, 0]]}]})";
  CHECK_THROWS_WITH_AS(open_design(dir.path / "bad.json", registry, {}), doctest::Contains("bad.json: op 0 (create)"),
                       InputError);
  CHECK(doc.state().design.ops.size() == 1);
}

TEST_CASE("a texture on a piece that a cut trims stays on the piece that keeps its id, on the same fabric") {
  const OperationRegistry registry = ops::default_registry();
  Document doc;
  nlohmann::json create = {{"op", "create"}, {"stroke", nlohmann::json::array()}};
  for (const auto& p : test::circle(6.0, 48)) create["stroke"].push_back({p.x(), p.y()});
  Model m;
  m.edge_length = 0.9;
  doc.commit(create, m, run_design_op(m, create, 0, registry, {}));
  const Model before = doc.model();
  REQUIRE(before.pattern.patches.size() == 2);
  const int32_t front = before.pattern.patches[0].id, back = before.pattern.patches[1].id;
  doc.set_texture(front, "/fabrics/gingham.png");
  doc.set_texture(back, "/fabrics/dots.png");
  // A cut across the bottom: the front and the back lose their lower part, a new cap closes it.
  const nlohmann::json cut = {{"op", "cut"}, {"stroke", {{-9.0, -3.5}, {9.0, -3.5}}}};
  Model after = doc.model();
  doc.commit(cut, after, run_design_op(after, cut, 1, registry, {}));
  const Pattern& p = doc.model().pattern;
  REQUIRE(p.patches.size() == 3);
  CHECK(doc.state().design.textures.at(front) == "/fabrics/gingham.png");
  CHECK(doc.state().design.textures.at(back) == "/fabrics/dots.png");
  CHECK(doc.state().design.textures.count(p.patches[2].id) == 0);  // the cap is a new piece, plain
  for (int32_t id : {front, back}) {
    CAPTURE(id);
    const Patch& old = before.pattern.patch(id);
    const Patch& kept = p.patch(id);
    CHECK(kept.area() < old.area());
    CHECK(kept.area() > 0.5 * old.area());  // the larger part stays under the id
    // The outline away from the cut is where it was on the fabric, bit for bit (the fit moves only the cut
    // edges, and relaxes the inside after them), so the image stays on the same cloth there.
    std::set<std::pair<double, double>> was;
    for (int32_t v = 0; v < old.num_vertices(); ++v) was.insert({old.uv(v).x(), old.uv(v).y()});
    const auto loops = kept.boundary_loops();
    REQUIRE(loops.size() == 1);
    size_t stayed = 0;
    for (int32_t v : loops.front()) stayed += was.count({kept.uv(v).x(), kept.uv(v).y()});
    // The old outline's points well above the cut (the stroke at y = -3.5; the front's (u, v) is the view
    // plane's, the back's mirrored in u) all stay.
    const auto old_loops = old.boundary_loops();
    size_t above = 0;
    for (int32_t v : old_loops.front()) above += old.uv(v).y() > -2.0;
    MESSAGE("outline points where they were: " << stayed << " of " << loops.front().size() << ", " << above
                                               << " of the old outline above y = -2");
    CHECK(above > 20);
    CHECK(stayed >= above);
  }
  CHECK(doc.undo());
  CHECK(doc.model().pattern.patches.size() == 2);
  CHECK(doc.state().design.textures.at(front) == "/fabrics/gingham.png");
}

TEST_CASE("the file dialog lists folders and designs, moves up and in, and names new files") {
  test::TempDir dir;
  std::filesystem::create_directories(dir.path / "Toys" / "old");
  std::filesystem::create_directories(dir.path / ".hidden");
  for (const char* f : {"bear.json", "Apple.JSON", "notes.txt", ".secret.json"}) std::ofstream(dir.path / f) << "{}";
  std::ofstream(dir.path / "Toys" / "fish.json") << "{}";
  FileBrowser b;
  REQUIRE(b.open(dir.path));
  std::vector<std::string> names;
  for (const auto& e : b.entries()) names.push_back((e.folder ? "d:" : "f:") + e.name);
  // Folders first, then design files by name regardless of case; other files and hidden names left out.
  CHECK(names == std::vector<std::string>{"d:Toys", "f:Apple.JSON", "f:bear.json"});
  b.show_hidden = true;
  b.refresh();
  CHECK(b.entries().size() == 5);
  b.show_hidden = false;
  CHECK_FALSE(b.pick("Toys"));  // a folder is entered, nothing chosen
  CHECK(b.folder() == dir.path / "Toys");
  REQUIRE(b.entries().size() == 2);
  CHECK(b.pick("fish.json"));
  CHECK(b.chosen() == dir.path / "Toys" / "fish.json");
  CHECK(b.pick("new-design.json"));  // Save As: a name that is not there yet
  CHECK(b.chosen() == dir.path / "Toys" / "new-design.json");
  CHECK_FALSE(b.pick("../escape.json"));
  CHECK(b.error().find("not a file name") != std::string::npos);
  CHECK_FALSE(b.pick(""));
  CHECK_FALSE(b.pick(".."));  // up
  CHECK(b.folder() == dir.path);
  // A folder that cannot be read keeps the listing and says why.
  CHECK_FALSE(b.open(dir.path / "missing"));
  CHECK(b.error().find("cannot read the folder") != std::string::npos);
  CHECK(b.folder() == dir.path);
  CHECK(b.entries().size() == 3);
  b.max_entries = 2;
  REQUIRE(b.open(dir.path));
  CHECK(b.entries().size() == 2);
  CHECK(b.error().find("only the first 2") != std::string::npos);
}

TEST_CASE("the recovery file holds the design and is removed on a clean exit") {
  test::TempDir dir;
  const auto path = dir.path / "state" / "recovery.json";
  Document doc;
  write_recovery(doc, path);  // nothing to recover
  CHECK_FALSE(std::filesystem::exists(path));
  nlohmann::json op = {{"op", "create"}, {"stroke", nlohmann::json::array()}};
  for (const auto& p : test::circle(5.0, 40)) op["stroke"].push_back({p.x(), p.y()});
  doc.commit(op, Model{}, OpReport{});
  write_recovery(doc, path);
  REQUIRE(std::filesystem::exists(path));
  CHECK(load_design_file(path.string()).ops[0] == op);
  clear_recovery(path);
  CHECK_FALSE(std::filesystem::exists(path));
}

TEST_CASE("the session runs gestures on a worker, publishes the inflating shape, and commits on poll" * doctest::test_suite("concurrent")) {
  const OperationRegistry registry = ops::default_registry();
  Document doc;
  Camera cam;
  Session session(doc, registry);
  Controller ctl(doc, session, cam, registry);
  ctl.view3d = {0, 0, 800, 600};
  std::vector<InputEvent> evs;
  const auto stroke = screen_circle(400, 300, 100, 60);
  for (size_t i = 0; i < stroke.size(); ++i) {
    InputEvent e;
    e.type = i == 0 ? InputEvent::Type::Down : (i + 1 == stroke.size() ? InputEvent::Type::Up : InputEvent::Type::Move);
    e.pos = stroke[i];
    ctl.handle(e);
  }
  CHECK(ctl.last_gesture == GestureKind::Create);
  CHECK(session.busy());
  bool saw_live = false;
  for (int i = 0; i < 2000 && session.busy(); ++i) {
    if (auto live = session.live()) saw_live = saw_live || live->mesh.num_vertices() > 0;
    const auto lines = session.poll();
    if (!lines.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  session.wait_idle();
  CHECK(saw_live);
  REQUIRE_FALSE(doc.empty());
  CHECK(doc.state().design.ops[0]["op"] == "create");
  // The stroke went in as view-plane cm: a 100 px radius at 0.06 cm per pixel is a 6 cm silhouette.
  const auto& pts = doc.state().design.ops[0]["stroke"];
  CHECK(std::hypot(pts[0][0].get<double>(), pts[0][1].get<double>()) == doctest::Approx(6.0).epsilon(0.01));
  CHECK(ctl.over_model({400, 300}));
  CHECK_FALSE(ctl.over_model({20, 20}));

  // A stroke across the model is a cut: it runs on the worker as the create did, and adds a patch.
  const auto cut = line({100, 330}, {700, 330}, 40);
  ctl.finish_stroke(cut);
  CHECK(ctl.last_gesture == GestureKind::Cut);
  CHECK(session.busy());
  session.wait_idle();
  session.poll();
  REQUIRE(doc.state().design.ops.size() == 2);
  CHECK(doc.state().design.ops[1]["op"] == "cut");
  CHECK(doc.model().pattern.patches.size() == 3);
  // A stroke from the top of the model out and back onto it is a part: offered as two suggestions, fat
  // and thin, computed at once; nothing reaches the document until one is clicked.
  std::vector<Eigen::Vector2d> ear = line({370, 215}, {375, 150}, 12);
  for (const auto& p : line({380, 145}, {420, 145}, 8)) ear.push_back(p);
  for (const auto& p : line({425, 150}, {430, 215}, 12)) ear.push_back(p);
  ctl.finish_stroke(ear);
  CHECK(ctl.last_gesture == GestureKind::Part);
  CHECK(session.offering());
  session.wait_idle();
  CHECK(session.poll().empty());
  CHECK(doc.state().design.ops.size() == 2);
  const auto offered = session.candidates();
  REQUIRE(offered.size() == 2);
  CHECK(offered[0].label == "fat");
  CHECK(offered[1].label == "thin");
  for (const auto& c : offered) {
    CHECK(c.finished);
    CHECK(c.usable);
    REQUIRE(c.shape);
    CHECK(c.shape->mesh.num_vertices() > doc.model().mesh.num_vertices());
  }
  // Another stroke while the choice is open is refused, not queued.
  ctl.finish_stroke(cut);
  CHECK(ctl.status().find("Choose one") != std::string::npos);
  CHECK_FALSE(session.busy());
  // A click on the second thumbnail keeps the thin one.
  const auto boxes = layout_thumbnails(ctl.view3d, 2);
  InputEvent click;
  click.type = InputEvent::Type::Down;
  click.pos = {boxes[1].x + 0.5 * boxes[1].width, boxes[1].y + 0.5 * boxes[1].height};
  ctl.handle(click);
  click.type = InputEvent::Type::Up;
  ctl.handle(click);
  CHECK_FALSE(session.offering());
  CHECK(ctl.stroke().empty());
  session.poll();
  REQUIRE(doc.state().design.ops.size() == 3);
  CHECK(doc.state().design.ops[2]["kind"] == "thin");
  CHECK(doc.model().pattern.patches.size() == 5);
  CHECK_FALSE(doc.model().attachments.empty());

  // A drag from just outside the rim, outward, pulls the rim seam live: the model follows the cursor
  // while the mouse moves, and on release the design records the grab and every cursor position.
  const size_t before_pull = doc.model().mesh.num_vertices();
  const Model before_pull_model = doc.model();
  {
    InputEvent e;
    e.type = InputEvent::Type::Down;
    e.pos = {503, 300};
    ctl.handle(e);
    CHECK(ctl.pulling());
    bool saw_pull = false;
    e.type = InputEvent::Type::Move;
    for (const auto& p : line({506, 300}, {540, 302}, 9)) {
      e.pos = p;
      ctl.handle(e);
      for (int k = 0; k < 200 && !saw_pull; ++k) {
        if (auto live = session.live()) saw_pull = live->op == "pull";
        if (!saw_pull) std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
    }
    CHECK(saw_pull);
    e.type = InputEvent::Type::Up;
    ctl.handle(e);
    CHECK_FALSE(ctl.pulling());
  }
  CHECK(ctl.last_gesture == GestureKind::Pull);
  session.wait_idle();
  REQUIRE(doc.state().design.ops.size() == 4);
  const nlohmann::json pull_op = doc.state().design.ops[3];
  CHECK(pull_op["op"] == "pull");
  CHECK(pull_op["drag"].size() == 10);  // nine moves and the release
  CHECK(doc.model().mesh.num_vertices() == static_cast<int32_t>(before_pull));  // the pattern grew, the topology stayed
  // What the window committed is what the design file replays: the op run from the drag's start.
  Model replayed = before_pull_model;
  run_design_op(replayed, pull_op, 3, registry, {});
  CHECK(replayed.mesh.x == doc.model().mesh.x);
  InputEvent undo;
  undo.type = InputEvent::Type::Key;
  undo.key = 'Z';
  undo.mods = kModCtrl;
  ctl.handle(undo);  // the pull
  CHECK(doc.state().design.ops.size() == 3);
  ctl.handle(undo);  // the part
  CHECK(doc.state().design.ops.size() == 2);
  CHECK(doc.model().attachments.empty());
  ctl.handle(undo);  // the cut
  CHECK(doc.state().design.ops.size() == 1);
  CHECK(doc.model().pattern.patches.size() == 2);
  ctl.handle(undo);  // the create
  CHECK(doc.empty());
  undo.mods = kModCtrl | kModShift;
  ctl.handle(undo);
  CHECK_FALSE(doc.empty());
  InputEvent key;
  key.type = InputEvent::Type::Key;
  key.key = 'P';
  ctl.handle(key);
  CHECK(ctl.show_pages);
  key.key = '1';
  ctl.handle(key);
  CHECK(ctl.subdivision == 1);
  // Textures go on pieces by index, into the document with an absolute path; a piece that is not there
  // is said, not faked.
  CHECK(ctl.set_texture(0, "fabric.png"));
  const auto& images = doc.state().design.textures;
  CHECK(images.at(doc.model().pattern.patches[0].id) == (std::filesystem::current_path() / "fabric.png").string());
  CHECK_FALSE(ctl.set_texture(9, "fabric.png"));
  CHECK(ctl.set_texture(0, ""));
  CHECK(images.empty());
  ctl.undo();  // the texture comes back with undo
  CHECK(images.size() == 1);
}

TEST_CASE("a new gesture while an operation runs is queued, and Esc cancels cleanly" * doctest::test_suite("concurrent")) {
  const OperationRegistry registry = ops::default_registry();
  Document doc;
  Session session(doc, registry);
  nlohmann::json op = {{"op", "create"}, {"stroke", nlohmann::json::array()}};
  for (const auto& p : test::circle(6.0, 48)) op["stroke"].push_back({p.x(), p.y()});
  session.submit(op);
  session.submit(op);  // queued behind the first
  session.cancel_all();  // returns at once; the worker stops at its next chunk
  session.wait_idle();
  CHECK_FALSE(session.busy());
  CHECK(doc.empty());  // nothing half-made, and nothing cancelled, reached the document
  // Queued work runs on the result of what is ahead of it: a second create meets a model already there.
  session.submit(op);
  session.submit(op);
  const auto both = session.wait_idle();
  REQUIRE(both.size() == 2);
  CHECK(doc.state().design.ops.size() == 1);
  CHECK(both[1].find("op 1 (create)") != std::string::npos);
  doc.replace({});
  // A submission after a failure, before the window polled, runs on the last good result (not on the
  // document, which does not have it yet): here a second create meets the first one's model.
  doc.replace({});
  session.submit(op);
  session.submit({{"op", "create"}, {"stroke", {{0, 0}, {1, 0}}}});  // fails
  while (session.working()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  session.submit(op);
  const auto after = session.wait_idle();
  REQUIRE(after.size() == 3);
  CHECK(doc.state().design.ops.size() == 1);
  CHECK(after[2].find("op 1 (create)") != std::string::npos);
  doc.replace({});
  // A bad operation reports its error and leaves the document as it was.
  session.submit({{"op", "create"}, {"stroke", {{0, 0}, {1, 0}}}});
  const auto bad = session.wait_idle();
  REQUIRE(bad.size() == 1);
  CHECK(bad[0].find("op 0 (create)") != std::string::npos);
  CHECK(doc.empty());
}

TEST_CASE("a part's two suggestions run at once and wait for a choice: a choice while they run, Esc, a refused one" * doctest::test_suite("concurrent")) {
  const OperationRegistry registry = ops::default_registry();
  Document doc;
  Session session(doc, registry);
  create_circle(session);
  REQUIRE(doc.state().design.ops.size() == 1);
  const uint64_t created = doc.revision();
  nlohmann::json part = {{"op", "part"}, {"stroke", nlohmann::json::array()}};
  for (int i = 0; i <= 24; ++i) {
    const double t = std::numbers::pi * i / 24;  // an arch from (-1.6, 4.5) over the top to (1.6, 4.5)
    part["stroke"].push_back({-1.6 * std::cos(t), 4.5 + 4.0 * std::sin(t)});
  }
  auto kind = [&](const char* k) {
    nlohmann::json op = part;
    op["kind"] = k;
    return op;
  };
  // Esc (cancel_all) takes neither, whether they are running or done.
  session.offer({kind("fat"), kind("thin")});
  CHECK(session.offering());
  session.cancel_all();
  CHECK_FALSE(session.offering());
  session.wait_idle();
  CHECK(session.poll().empty());
  CHECK(doc.revision() == created);
  // Chosen while they run: the other stops, the chosen one is committed when it ends.
  session.offer({kind("fat"), kind("thin")});
  CHECK(session.choose(0));
  CHECK_FALSE(session.choose(1));  // one choice per offer
  const auto lines = session.wait_idle();
  CHECK_FALSE(session.offering());
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].find("part (fat)") != std::string::npos);
  REQUIRE(doc.state().design.ops.size() == 2);
  CHECK(doc.state().design.ops[1]["kind"] == "fat");
  CHECK(doc.model().attachments.empty());  // a fat part is sewn in, not attached
  // The kept model is what `plushie run` makes of the recorded design.
  Model replayed;
  for (size_t i = 0; i < doc.state().design.ops.size(); ++i)
    run_design_op(replayed, doc.state().design.ops[i], i, registry, {});
  CHECK(replayed.mesh.x == doc.model().mesh.x);
  CHECK(replayed.pattern.patches.size() == doc.model().pattern.patches.size());
  doc.undo();
  // A suggestion that cannot be made is shown as such and cannot be chosen; the other can.
  nlohmann::json bad = part;
  bad["kind"] = "round";
  session.offer({bad, kind("thin")});
  session.wait_idle();
  const auto offered = session.candidates();
  REQUIRE(offered.size() == 2);
  CHECK(offered[0].finished);
  CHECK_FALSE(offered[0].usable);
  CHECK(offered[0].message.find("kind") != std::string::npos);
  CHECK(offered[1].usable);
  CHECK_FALSE(session.choose(0));
  CHECK(session.offering());
  // It gets no thumbnail: the one thumbnail shown is the thin one, and a click on it keeps that.
  CHECK(shown_candidates(offered) == std::vector<size_t>{1});
  Camera cam;
  Controller ctl(doc, session, cam, registry);
  ctl.view3d = {0, 0, 800, 600};
  const Viewport box = layout_thumbnails(ctl.view3d, 1).front();
  InputEvent click;
  click.type = InputEvent::Type::Down;
  click.pos = {box.x + 10.0, box.y + 10.0};
  ctl.handle(click);
  CHECK_FALSE(session.offering());
  session.poll();
  REQUIRE(doc.state().design.ops.size() == 2);
  CHECK(doc.state().design.ops[1]["kind"] == "thin");
  CHECK_FALSE(doc.model().attachments.empty());
  doc.undo();
  // Neither can be made (ends too close for a base): the offer closes by itself and says why, once.
  nlohmann::json close = {{"op", "part"}, {"stroke", {{0.0, 5.0}, {0.0, 9.0}, {0.05, 5.0}}}};
  nlohmann::json close_fat = close, close_thin = close;
  close_fat["kind"] = "fat";
  close_thin["kind"] = "thin";
  session.offer({close_fat, close_thin});
  const auto why = session.wait_idle();
  CHECK_FALSE(session.offering());
  REQUIRE(why.size() == 1);
  CHECK(why[0].find("too close for a base") != std::string::npos);
  CAPTURE(why[0]);
  CHECK(why[0].find("too close", why[0].find("too close") + 1) == std::string::npos);
  CHECK(doc.state().design.ops.size() == 1);
}

TEST_CASE("a piece's edge dragged in the 2D view: the model follows live, and the committed pull is the op replayed" * doctest::test_suite("concurrent")) {
  const OperationRegistry registry = ops::default_registry();
  Document doc;
  Session session(doc, registry);
  create_circle(session);
  REQUIRE(doc.state().design.ops.size() == 1);
  const Model start = doc.model();
  const Patch& front = start.pattern.patches.front();
  int32_t right = 0;
  for (int32_t i = 0; i < front.num_vertices(); ++i)
    if (front.uv(i).x() > front.uv(right).x()) right = i;
  const Eigen::Vector2d grab = front.uv(right);
  session.drag_start_pattern(front.id, grab);
  bool saw = false;
  nlohmann::json drag = nlohmann::json::array();
  for (int k = 1; k <= 5; ++k) {
    const Eigen::Vector2d cursor = grab + Eigen::Vector2d(0.3 * k, 0.05 * k);
    drag.push_back({cursor.x(), cursor.y()});
    session.drag_to(cursor);
    for (int w = 0; w < 300 && !saw; ++w) {
      if (auto live = session.live()) saw = live->op == "pattern-pull";
      if (!saw) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  }
  CHECK(saw);
  session.drag_end();
  CHECK(session.poll().empty());  // nothing of the live drag reaches the document
  const nlohmann::json op = {{"op", "pattern-pull"}, {"patch", front.id}, {"grab", {grab.x(), grab.y()}}, {"drag", drag}};
  session.submit(op, true);
  session.wait_idle();
  REQUIRE(doc.state().design.ops.size() == 2);
  Model replayed = start;
  run_design_op(replayed, op, 1, registry, {});
  CHECK(replayed.mesh.x == doc.model().mesh.x);
  CHECK((doc.model().pattern.patches.front().uv(right) - (grab + Eigen::Vector2d(1.5, 0.25))).norm() < 1e-9);
}

TEST_CASE("replay files are checked with the JSON path of what is wrong") {
  CHECK_THROWS_WITH_AS(parse_replay("[]"), doctest::Contains("not a JSON object"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"events": []})"), doctest::Contains("$.plushie-replay"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"stroke": [[0, 1e999]]}]})"),
                       doctest::Contains("malformed JSON"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"stroke": [[0, "a"]]}]})"),
                       doctest::Contains("$.events[0].stroke[0]"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"key": "Enter"}]})"),
                       doctest::Contains("$.events[0].key"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "window": [10, 10], "events": []})"),
                       doctest::Contains("$.window"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"jump": 1}]})"),
                       doctest::Contains("not an event"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"mouse": "hover", "at": [1, 2]}]})"),
                       doctest::Contains("$.events[0].mouse"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"mouse": "down"}]})"),
                       doctest::Contains("$.events[0].at: missing"), InputError);
  const ReplayScript m = parse_replay(
      R"({"plushie-replay": 1, "events": [{"mouse": "down", "at": [1, 2]}, {"frames": 2}, {"mouse": "move", "at": [3, 4]},
         {"mouse": "up", "at": [3, 4], "button": "right"}]})");
  REQUIRE(m.steps.size() == 4);
  CHECK(m.steps[0].event.type == InputEvent::Type::Down);
  CHECK(m.steps[2].event.type == InputEvent::Type::Move);
  CHECK(m.steps[2].event.pos == Eigen::Vector2d(3, 4));
  CHECK(m.steps[3].event.button == MouseButton::Right);
  const ReplayScript s = parse_replay(
      R"({"plushie-replay": 1, "window": [640, 480], "events": [{"stroke": [[1, 2], [3, 4]]}, {"wait": "idle"},
         {"key": "z", "ctrl": true}, {"scroll": 2, "at": [5, 6]}, {"frames": 3}, {"screenshot": "a.png"}]})");
  CHECK(s.width == 640);
  REQUIRE(s.steps.size() == 8);  // down, move, up, wait, key, scroll, frames, screenshot
  CHECK(s.steps[0].event.type == InputEvent::Type::Down);
  CHECK(s.steps[4].event.key == 'Z');
  CHECK(s.steps[4].event.mods == kModCtrl);
  CHECK(s.steps[7].path == "a.png");
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"dialog": "print"}]})"),
                       doctest::Contains("$.events[0].dialog: \"print\" is not a dialog"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"dialog": "open", "folder": 3}]})"),
                       doctest::Contains("$.events[0].folder"), InputError);
  const ReplayScript d = parse_replay(R"({"plushie-replay": 1, "events": [{"dialog": "save-as", "folder": "x"}]})");
  REQUIRE(d.steps.size() == 1);
  CHECK(d.steps[0].kind == ReplayStep::Kind::Dialog);
  CHECK(d.steps[0].path == "save-as");
  CHECK(d.steps[0].folder == "x");
  const ReplayScript b = parse_replay(R"({"plushie-replay": 1, "events": [{"press": "toolbar/Save as"}]})");
  REQUIRE(b.steps.size() == 1);
  CHECK(b.steps[0].kind == ReplayStep::Kind::Press);
  CHECK(b.steps[0].path == "toolbar/Save as");
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"press": "Save"}]})"),
                       doctest::Contains("$.events[0].press: not a button"), InputError);
  CHECK_THROWS_WITH_AS(parse_replay(R"({"plushie-replay": 1, "events": [{"press": 1}]})"),
                       doctest::Contains("$.events[0].press"), InputError);
}

TEST_CASE("the shipped replay, played without a window, gives the design that plushie run replays") {
  const ReplayScript script = load_replay(test::source_path("examples/replays/bear-session.json"));
  const OperationRegistry registry = ops::default_registry();
  Document doc;
  Camera cam;
  Session session(doc, registry);
  Controller ctl(doc, session, cam, registry);
  play_headless(script, ctl, session);
  session.wait_idle();
  REQUIRE(doc.state().design.ops.size() == 1);  // the body: the cut undone, redone, undone; ears wait for their op
  CHECK(doc.can_redo());
  CHECK(ctl.connectors);
  const Replay again = replay_design(parse_design(design_text(doc.state().design)), registry, {});
  CHECK(again.model.mesh.x == doc.model().mesh.x);
  CHECK(again.model.mesh.z == doc.model().mesh.z);
}

TEST_CASE("a piece dragged on the printable pages becomes a manual position the layout keeps") {
  const OperationRegistry registry = ops::default_registry();
  nlohmann::json op = {{"op", "create"}, {"stroke", nlohmann::json::array()}};
  for (const auto& p : test::circle(3.5, 48)) op["stroke"].push_back({p.x(), p.y()});
  DocState st;
  Model model;
  model.edge_length = 0.5;
  st.reports.push_back(run_design_op(model, op, 0, registry, {}));
  st.model = std::make_shared<const Model>(std::move(model));
  st.design.ops.push_back(op);
  const print::PrintJob job = print::make_print_job(*st.model, {}, "t");
  REQUIRE_FALSE(job.layout.pages.empty());
  REQUIRE_FALSE(job.layout.pages[0].tile);
  REQUIRE(job.layout.pages[0].items.size() >= 1);
  const print::Placement before = job.layout.pages[0].items[0];
  const int32_t patch = job.pieces[before.piece].patch_id;
  // Down by 4 cm, if there is room below; else up.
  const Eigen::Vector2d delta(0.0, before.offset.y() + 12 < job.layout.content.max().y() ? 4.0 : -4.0);
  nlohmann::json pr;
  try {
    pr = place_piece(st, job, 0, 0, delta);
  } catch (const InputError& e) {
    FAIL("refused: " << e.what());
  }
  REQUIRE(pr["positions"].size() == 1);
  CHECK(pr["positions"][0]["patch"] == patch);
  CHECK(pr["positions"][0]["page"] == 0);
  CHECK(pr["positions"][0]["x"].get<double>() == doctest::Approx(before.offset.x()).epsilon(0.01));
  // The layout made with the new options puts the piece there.
  const print::PrintJob again = print::make_print_job(*st.model, print::read_print_options(pr, "$.print"), "t");
  bool found = false;
  for (const auto& item : again.layout.pages[0].items)
    if (again.pieces[item.piece].patch_id == patch) {
      found = true;
      CHECK(item.manual);
      CHECK((item.offset - (before.offset + delta)).norm() < 0.02);
    }
  CHECK(found);
  // Off the page's top: refused with the reason, nothing returned.
  CHECK_THROWS_AS(place_piece(st, job, 0, 0, Eigen::Vector2d(0, -100)), InputError);
  CHECK_THROWS_AS(place_piece(st, job, 7, 0, delta), InputError);
}

TEST_CASE("the 2D view fills a piece with a coarse mesh of its outline, a piece with a hole with its own triangles") {
  const Model m = test::pillow(10.0, 0.3);
  for (const Patch& p : m.pattern.patches) {
    const PieceShape shape = piece_shape(p);
    REQUIRE(shape.loops.size() == 1);
    CHECK(shape.loops[0].size() == p.boundary_loops()[0].size());
    double area = 0.0;
    for (const auto& t : shape.fill) {
      const double a = triangle_area(t[0], t[1], t[2]);
      CHECK(a > 0.0);
      area += a;
    }
    CHECK(area == doctest::Approx(p.area()).epsilon(1e-9));
    CHECK(shape.fill.size() * 5 < static_cast<size_t>(p.num_triangles()));
    CHECK(shape.box.min().x() == doctest::Approx(-10.0).epsilon(1e-3));
    CHECK(shape.box.max().y() == doctest::Approx(10.0).epsilon(1e-3));
  }
  // A square ring: outer corners 0-3, inner 4-7, eight triangles.
  const std::vector<Eigen::Vector2d> uv = {{0, 0}, {3, 0}, {3, 3}, {0, 3}, {1, 1}, {2, 1}, {2, 2}, {1, 2}};
  const std::vector<std::array<int32_t, 3>> tris = {{0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},
                                                    {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
  const Patch ring = Patch::from_triangles(1, "ring", uv, tris, {0, 1, 2, 3, 4, 5, 6, 7});
  const PieceShape shape = piece_shape(ring);
  CHECK(shape.loops.size() == 2);
  REQUIRE(shape.fill.size() == tris.size());
  double area = 0.0;
  for (const auto& t : shape.fill) area += triangle_area(t[0], t[1], t[2]);
  CHECK(area == doctest::Approx(8.0));
  // A folded piece (a fit step's patch may fold): its outline crosses itself, so its own triangles.
  const std::vector<Eigen::Vector2d> bow = {{0, 0}, {2, 0}, {0, 1}, {-1, 0.5}};  // the second triangle flipped
  const std::vector<std::array<int32_t, 3>> bow_tris = {{0, 1, 2}, {1, 3, 2}};
  const Patch folded = Patch::from_triangles(2, "folded", bow, bow_tris, {0, 1, 2, 3});
  const PieceShape fold_shape = piece_shape(folded);
  REQUIRE(fold_shape.loops.size() == 1);
  CHECK_FALSE(is_simple_polygon(fold_shape.loops[0]));
  CHECK(fold_shape.fill.size() == bow_tris.size());
}

TEST_CASE("the undo history drops its oldest models beyond its memory budget, and shared models count once") {
  const Model pillow = test::pillow(5.0, 0.8);
  const size_t one = approx_bytes(pillow);
  CHECK(one > static_cast<size_t>(pillow.mesh.num_vertices()) * 100);  // the arrays are counted
  Document doc;
  doc.history_budget = one * 7 / 2;  // room for three models
  for (int k = 1; k <= 4; ++k) {
    Model m = pillow;
    m.mesh.x[0] = static_cast<float>(k);  // tells the states apart
    doc.commit(nlohmann::json{{"op", "create"}, {"step", k}}, std::move(m), OpReport{});
  }
  CHECK(doc.undo_depth() == 4);  // the empty canvas and models 1 to 3
  // The next step puts model 4 into the history too: the canvas and model 1 go. Images change the
  // design, not the model: those steps share it and cost the budget nothing.
  const int32_t front = doc.model().pattern.patches[0].id;
  for (int k = 0; k < 10; ++k) doc.set_texture(front, "fabric-" + std::to_string(k) + ".png");
  CHECK(doc.undo_depth() == 12);
  for (int k = 0; k < 10; ++k) REQUIRE(doc.undo());
  CHECK(doc.model().mesh.x[0] == 4.0f);
  CHECK(doc.state().design.textures.empty());
  CHECK(doc.undo());
  CHECK(doc.model().mesh.x[0] == 3.0f);
  CHECK(doc.undo());
  CHECK(doc.model().mesh.x[0] == 2.0f);
  CHECK_FALSE(doc.undo());
  CHECK(doc.state().design.ops.size() == 2);
}
