// End to end: plushie-gui under Xvfb (Mesa's software OpenGL) replays the shipped session, and the
// screenshot shows the model where its silhouette was drawn, and the design it saved replays with
// `plushie run` to the very pattern the window exported.
#include <doctest/doctest.h>
#include <stb_image.h>
#include <stb_image_write.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include <cstdlib>

#include "frontends/designer/controller.hpp"
#include "frontends/designer/gesture.hpp"
#include "frontends/designer/replay.hpp"
#include "support/fixtures.hpp"

using namespace plushie;

namespace {

struct Image {
  int w = 0, h = 0;
  std::vector<unsigned char> px;
  Eigen::Vector3i at(int x, int y) const {
    const unsigned char* p = &px[(static_cast<size_t>(y) * w + x) * 4];
    return {p[0], p[1], p[2]};
  }
};

Image load_png(const std::filesystem::path& p) {
  Image img;
  int n = 0;
  unsigned char* data = stbi_load(p.string().c_str(), &img.w, &img.h, &n, 4);
  REQUIRE_MESSAGE(data, "cannot read " << p);
  img.px.assign(data, data + static_cast<size_t>(img.w) * img.h * 4);
  stbi_image_free(data);
  return img;
}

bool inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x())
      in = !in;
  return in;
}

int run(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

}  // namespace

TEST_CASE("plushie-gui replays a session under Xvfb: the model is on screen and the saved design replays") {
  REQUIRE_MESSAGE(run("command -v xvfb-run > /dev/null") == 0, "xvfb-run is missing (tools/deps.sh installs xvfb)");
  test::TempDir dir;
  const std::string replay = test::source_path("examples/replays/bear-session.json");
  const std::string gui = "cd '" + dir.path.string() + "' && xvfb-run -a -s '-screen 0 1280x800x24' '" PLUSHIE_GUI "' --replay '" +
                          replay + "' --screenshot shot.png --save saved.json --export gui-out --recovery recovery.json 2> gui.log";
  const int rc = run(gui);
  INFO(test::read_file(dir.path / "gui.log"));
  REQUIRE(rc == 0);

  const Image img = load_png(dir.path / "shot.png");
  REQUIRE(img.w == 1280);
  REQUIRE(img.h == 720);
  // The silhouette as drawn: the replay's first stroke.
  const designer::ReplayScript script = designer::load_replay(replay);
  std::vector<Eigen::Vector2d> stroke;
  for (const auto& st : script.steps) {
    if (st.kind != designer::ReplayStep::Kind::Input) break;
    stroke.push_back(st.event.pos);
    if (st.event.type == designer::InputEvent::Type::Up) break;
  }
  REQUIRE(stroke.size() > 20);
  const Eigen::Vector3i background = img.at(20, 60);
  const designer::Viewport view = designer::layout_view3d(img.w, img.h);
  int in_total = 0, in_model = 0, out_total = 0, out_background = 0;
  for (int y = view.y + 4; y < view.y + view.height - 4; y += 6)
    for (int x = view.x + 4; x < view.x + view.width - 4; x += 6) {
      const Eigen::Vector2d p(x, y);
      const double edge = designer::distance_to_polylines(p, {stroke});
      const bool is_background = (img.at(x, y) - background).cwiseAbs().maxCoeff() <= 6;
      if (inside(stroke, p) && edge > 12) {
        ++in_total;
        in_model += !is_background;
      } else if (!inside(stroke, p) && edge > 25) {
        ++out_total;
        out_background += is_background;
      }
    }
  CAPTURE(in_total);
  CAPTURE(out_total);
  CHECK(in_total > 500);
  CHECK(in_model >= 0.97 * in_total);          // the model covers what was drawn ...
  CHECK(out_background >= 0.98 * out_total);   // ... and nothing else
  // Not blank: shading gives the model many tones.
  std::set<int> tones;
  for (size_t i = 0; i < img.px.size(); i += 4 * 97) tones.insert(img.px[i] << 16 | img.px[i + 1] << 8 | img.px[i + 2]);
  CHECK(tones.size() > 40);
  const Image mid = load_png(dir.path / "inflating.png");  // the replay's screenshot during inflation
  CHECK(mid.w == 1280);

  const int cli = run("cd '" + dir.path.string() + "' && '" PLUSHIE_CLI "' run saved.json --out cli-out 2> cli.log");
  REQUIRE(cli == 0);
  CHECK(test::read_file(dir.path / "cli-out" / "pattern.json") == test::read_file(dir.path / "gui-out" / "pattern.json"));
  CHECK(test::read_file(dir.path / "cli-out" / "model.obj") == test::read_file(dir.path / "gui-out" / "model.obj"));
  CHECK_FALSE(std::filesystem::exists(dir.path / "recovery.json"));  // replays never write the recovery file
}

TEST_CASE("a bear cub drawn, both ears added as thin parts, the bottom cut, undone and redone: on screen and saved") {
  REQUIRE(run("command -v xvfb-run > /dev/null") == 0);
  test::TempDir dir;
  const std::string replay = test::source_path("examples/replays/bear-cub-session.json");
  const int rc = run("cd '" + dir.path.string() + "' && xvfb-run -a -s '-screen 0 1280x800x24' '" PLUSHIE_GUI "' --replay '" +
                     replay + "' --screenshot shot.png --save saved.json --export gui-out --recovery recovery.json 2> gui.log");
  INFO(test::read_file(dir.path / "gui.log"));
  REQUIRE(rc == 0);
  const nlohmann::json saved = nlohmann::json::parse(test::read_file(dir.path / "saved.json"));
  REQUIRE(saved["ops"].size() == 4);
  CHECK(saved["ops"][0]["op"] == "create");
  CHECK(saved["ops"][1]["op"] == "part");
  CHECK(saved["ops"][1]["kind"] == "thin");
  CHECK(saved["ops"][2]["op"] == "part");
  CHECK(saved["ops"][3]["op"] == "cut");
  // The strokes as drawn (window pixels): the body, the two ears, the cut.
  const nlohmann::json events = nlohmann::json::parse(test::read_file(replay))["events"];
  std::vector<std::vector<Eigen::Vector2d>> strokes;
  for (const auto& e : events)
    if (e.contains("stroke")) {
      strokes.emplace_back();
      for (const auto& p : e["stroke"]) strokes.back().emplace_back(p[0].get<double>(), p[1].get<double>());
    }
  REQUIRE(strokes.size() == 4);
  double cut_y = 0.0;
  for (const auto& p : strokes[3]) cut_y += p.y() / static_cast<double>(strokes[3].size());
  const Image img = load_png(dir.path / "shot.png");
  const Eigen::Vector3i background = img.at(20, 60);
  const designer::Viewport view = designer::layout_view3d(img.w, img.h);
  // The model should be where the body was drawn above the cut, and where each ear was drawn (its stroke
  // closed by its base); nothing elsewhere. Pixels near any stroke are not judged.
  int in_total = 0, in_model = 0, out_total = 0, out_background = 0;
  for (int y = view.y + 4; y < view.y + view.height - 4; y += 6)
    for (int x = view.x + 4; x < view.x + view.width - 4; x += 6) {
      const Eigen::Vector2d p(x, y);
      const double near = designer::distance_to_polylines(p, strokes);
      const bool is_background = (img.at(x, y) - background).cwiseAbs().maxCoeff() <= 6;
      const bool in_ear = inside(strokes[1], p) || inside(strokes[2], p);
      const bool in_body = inside(strokes[0], p) && y < cut_y - 25;
      const bool cut_off = y > cut_y + 25;
      if ((in_body || in_ear) && near > 12) {
        ++in_total;
        in_model += !is_background;
      } else if ((!inside(strokes[0], p) && !in_ear && near > 25) || (cut_off && near > 25)) {
        ++out_total;
        out_background += is_background;
      }
    }
  CAPTURE(in_total);
  CAPTURE(out_total);
  CHECK(in_total > 500);
  CHECK(in_model >= 0.97 * in_total);
  CHECK(out_background >= 0.98 * out_total);
  const int cli = run("cd '" + dir.path.string() + "' && '" PLUSHIE_CLI "' run saved.json --out cli-out 2> cli.log");
  REQUIRE(cli == 0);
  CHECK(test::read_file(dir.path / "cli-out" / "pattern.json") == test::read_file(dir.path / "gui-out" / "pattern.json"));
  CHECK(test::read_file(dir.path / "cli-out" / "model.obj") == test::read_file(dir.path / "gui-out" / "model.obj"));
}

TEST_CASE("a part stroke shows its fat and thin suggestions as thumbnails, and a click on one keeps it") {
  REQUIRE(run("command -v xvfb-run > /dev/null") == 0);
  test::TempDir dir;
  const std::string replay = test::source_path("examples/replays/bear-cub-parts.json");
  const int rc = run("cd '" + dir.path.string() + "' && xvfb-run -a -s '-screen 0 1280x800x24' '" PLUSHIE_GUI "' --replay '" +
                     replay + "' --save saved.json --recovery recovery.json 2> gui.log");
  INFO(test::read_file(dir.path / "gui.log"));
  REQUIRE(rc == 0);
  const nlohmann::json saved = nlohmann::json::parse(test::read_file(dir.path / "saved.json"));
  REQUIRE(saved["ops"].size() == 2);
  CHECK(saved["ops"][1]["op"] == "part");
  CHECK(saved["ops"][1]["kind"] == "fat");  // the first thumbnail was clicked
  // While the choice is open, each thumbnail shows a model: shaded pixels on its white background, more
  // than a fifth of its inside; once one is kept, the thumbnails are gone (the view's background there).
  const Image choice = load_png(dir.path / "designer-part-choice.png");
  const Image kept = load_png(dir.path / "designer-part-kept.png");
  const designer::Viewport view = designer::layout_view3d(choice.w, choice.h);
  const Eigen::Vector3i background = choice.at(view.x + 20, view.y + view.height - 20);
  for (const designer::Viewport& b : designer::layout_thumbnails(view, 2)) {
    int total = 0, shaded = 0, white = 0, gone = 0;
    for (int y = b.y + 24; y < b.y + b.height - 24; y += 3)
      for (int x = b.x + 6; x < b.x + b.width - 6; x += 3) {
        ++total;
        const Eigen::Vector3i c = choice.at(x, y);
        const bool is_white = c.minCoeff() >= 250;
        white += is_white;
        shaded += !is_white && (c - background).cwiseAbs().maxCoeff() > 6;
        gone += (kept.at(x, y) - background).cwiseAbs().maxCoeff() <= 6;
      }
    CAPTURE(b.x);
    CHECK(shaded > total / 5);
    CHECK(white > total / 5);
    // The body in the main view may reach under a thumbnail: most of it is background after the choice.
    CHECK(gone > total / 2);
  }
}

TEST_CASE("a seam dragged in the window pulls the model live, and the saved pull replays to the window's pattern") {
  REQUIRE(run("command -v xvfb-run > /dev/null") == 0);
  test::TempDir dir;
  const std::string replay = test::source_path("examples/replays/bear-cub-pull.json");
  const int rc = run("cd '" + dir.path.string() + "' && xvfb-run -a -s '-screen 0 1280x800x24' '" PLUSHIE_GUI "' --replay '" +
                     replay + "' --save saved.json --export gui-out --recovery recovery.json 2> gui.log");
  INFO(test::read_file(dir.path / "gui.log"));
  REQUIRE(rc == 0);
  const nlohmann::json saved = nlohmann::json::parse(test::read_file(dir.path / "saved.json"));
  REQUIRE(saved["ops"].size() == 2);
  CHECK(saved["ops"][1]["op"] == "pull");
  CHECK(saved["ops"][1]["drag"].size() == 12);  // every cursor position after the grab
  // The model reaches out where the drag ended: right of the body's drawn outline.
  const nlohmann::json events = nlohmann::json::parse(test::read_file(replay))["events"];
  const auto& drag = events[2]["stroke"];
  const Eigen::Vector2d end(drag.back()[0].get<double>(), drag.back()[1].get<double>());
  const Image img = load_png(dir.path / "designer-pull.png");
  const Eigen::Vector3i background = img.at(20, 60);
  CHECK((img.at(int(end.x()) - 10, int(end.y())) - background).cwiseAbs().maxCoeff() > 6);
  const int cli = run("cd '" + dir.path.string() + "' && '" PLUSHIE_CLI "' run saved.json --out cli-out 2> cli.log");
  REQUIRE(cli == 0);
  CHECK(test::read_file(dir.path / "cli-out" / "pattern.json") == test::read_file(dir.path / "gui-out" / "pattern.json"));
  CHECK(test::read_file(dir.path / "cli-out" / "model.obj") == test::read_file(dir.path / "gui-out" / "model.obj"));
}

TEST_CASE("a texture image chosen for a piece is drawn on the model") {
  REQUIRE(run("command -v xvfb-run > /dev/null") == 0);
  test::TempDir dir;
  // A red and blue checker, 64 x 64 pixels in squares of 16.
  std::vector<unsigned char> px(64 * 64 * 3);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const bool red = ((x / 16) + (y / 16)) % 2 == 0;
      unsigned char* p = &px[(y * 64 + x) * 3];
      p[0] = red ? 255 : 20;
      p[1] = 20;
      p[2] = red ? 20 : 255;
    }
  REQUIRE(stbi_write_png((dir.path / "checker.png").string().c_str(), 64, 64, 3, px.data(), 64 * 3));
  // The shipped session's body stroke, then the texture on the front piece.
  const nlohmann::json shipped = nlohmann::json::parse(test::read_file(test::source_path("examples/replays/bear-session.json")));
  const nlohmann::json replay = {{"plushie-replay", 1}, {"window", {1280, 720}},
                                 {"events", {shipped["events"][0], {{"wait", "idle"}}, {{"texture", "checker.png"}, {"piece", 0}},
                                             {{"texture", "missing.png"}, {"piece", 1}}, {{"key", "P"}}, {{"frames", 2}},
                                             {{"screenshot", "textured.png"}}}}};
  std::ofstream(dir.path / "replay.json") << replay.dump();
  const int rc = run("cd '" + dir.path.string() + "' && xvfb-run -a -s '-screen 0 1280x800x24' '" PLUSHIE_GUI
                     "' --replay replay.json --recovery recovery.json 2> gui.log");
  INFO(test::read_file(dir.path / "gui.log"));
  REQUIRE(rc == 0);  // a missing image is said in the status bar, not fatal
  const Image img = load_png(dir.path / "textured.png");
  std::vector<Eigen::Vector2d> stroke;
  for (const auto& p : shipped["events"][0]["stroke"]) stroke.emplace_back(p[0].get<double>(), p[1].get<double>());
  int inside_px = 0, reds = 0, blues = 0;
  for (int y = 40; y < 690; y += 3)
    for (int x = 4; x < 790; x += 3) {
      const Eigen::Vector2d q(x, y);
      if (!inside(stroke, q) || designer::distance_to_polylines(q, {stroke}) < 12) continue;
      ++inside_px;
      const Eigen::Vector3i c = img.at(x, y);
      reds += c[0] > 140 && c[1] < 90 && c[2] < 90;
      blues += c[2] > 140 && c[0] < 90 && c[1] < 90;
    }
  CAPTURE(inside_px);
  CAPTURE(reds);
  CAPTURE(blues);
  CHECK(reds > inside_px / 10);
  CHECK(blues > inside_px / 10);
  // P: the 2D view shows the printable pages, pure white on its off-white background.
  const designer::Viewport view3d = designer::layout_view3d(img.w, img.h);
  int area = 0, paper = 0;
  for (int y = view3d.y + 2; y < view3d.y + view3d.height - 2; y += 3)
    for (int x = view3d.width + 8; x < img.w - 2; x += 3) {
      ++area;
      paper += img.at(x, y) == Eigen::Vector3i(255, 255, 255);
    }
  CAPTURE(paper);
  CHECK(paper > area / 20);
}

TEST_CASE("the window's own buttons save through the Save as dialog, and saving over a file asks first") {
  REQUIRE(run("command -v xvfb-run > /dev/null") == 0);
  test::TempDir dir;
  const nlohmann::json shipped = nlohmann::json::parse(test::read_file(test::source_path("examples/replays/bear-session.json")));
  // Save as -> the dialog lists the folder, named design.json -> Save. Then an image on a piece, and the
  // same again: the file exists now, so the window asks, and Replace writes the design with its image.
  const nlohmann::json events = {shipped["events"][0], {{"wait", "idle"}},
                                 {{"press", "toolbar/Save as"}}, {{"frames", 3}},
                                 {{"press", "Save the design as/Save"}}, {{"frames", 3}},
                                 {{"texture", "fabric.png"}, {"piece", 0}},
                                 {{"press", "toolbar/Save as"}}, {{"frames", 3}},
                                 {{"press", "Save the design as/Save"}}, {{"frames", 3}},
                                 {{"press", "Replace the file?/Replace"}}, {{"frames", 2}}};
  std::ofstream(dir.path / "replay.json") << nlohmann::json{{"plushie-replay", 1}, {"window", {1280, 720}}, {"events", events}}.dump();
  const std::string gui = "cd '" + dir.path.string() + "' && xvfb-run -a -s '-screen 0 1280x800x24' '" PLUSHIE_GUI "' --replay ";
  const int rc = run(gui + "replay.json --recovery recovery.json 2> gui.log");
  INFO(test::read_file(dir.path / "gui.log"));
  REQUIRE(rc == 0);
  REQUIRE(std::filesystem::exists(dir.path / "design.json"));
  const nlohmann::json saved = nlohmann::json::parse(test::read_file(dir.path / "design.json"));
  CHECK(saved["ops"].size() == 1);
  REQUIRE(saved.contains("textures"));  // the second save, after the question
  CHECK(saved["textures"][0]["image"] == "fabric.png");
  CHECK(run("cd '" + dir.path.string() + "' && '" PLUSHIE_CLI "' run design.json --out cli-out 2> cli.log") == 0);
  // A button that is not on the screen fails the replay and says which buttons there are.
  std::ofstream(dir.path / "bad.json") << R"({"plushie-replay": 1, "events": [{"frames": 2}, {"press": "toolbar/Nope"}]})";
  CHECK(run(gui + "bad.json --recovery recovery.json 2> bad.log") == 1);
  const std::string log = test::read_file(dir.path / "bad.log");
  CHECK(log.find("no button \"toolbar/Nope\"") != std::string::npos);
  CHECK(log.find("toolbar/Save as") != std::string::npos);
}
