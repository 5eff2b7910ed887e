#include "frontends/cli/cli.hpp"

#include <doctest/doctest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "support/fixtures.hpp"

using namespace plushie;
namespace fs = std::filesystem;

namespace {

struct CliResult {
  int code;
  std::string out, err;
};

CliResult invoke(std::vector<std::string> args) {
  std::ostringstream out, err;
  const int code = cli::run_cli(args, out, err);
  return {code, out.str(), err.str()};
}

std::string write_design(const test::TempDir& dir, const std::string& name, const std::string& text) {
  const auto p = dir.path / name;
  std::ofstream(p) << text;
  return p.string();
}

std::string circle_design(double r, double edge) {
  nlohmann::json stroke = nlohmann::json::array();
  for (const auto& p : test::circle(r, 48)) stroke.push_back({p.x(), p.y()});
  return nlohmann::json{{"plushie", 1}, {"edge_length", edge}, {"ops", {{{"op", "create"}, {"stroke", stroke}}}}}.dump();
}

std::vector<std::array<double, 3>> obj_vertices(const std::string& obj) {
  std::vector<std::array<double, 3>> v;
  std::istringstream in(obj);
  std::string tag;
  for (std::string line; std::getline(in, line);) {
    std::istringstream l(line);
    if (l >> tag && tag == "v") {
      std::array<double, 3> p{};
      l >> p[0] >> p[1] >> p[2];
      v.push_back(p);
    }
  }
  return v;
}

}  // namespace

TEST_CASE("help and version") {
  CHECK(invoke({"--help"}).code == 0);
  CHECK(invoke({"--help"}).out.find("plushie run DESIGN.json --out DIR") != std::string::npos);
  CHECK(invoke({"--version"}).out.find("plushie ") == 0);
  CHECK(invoke({}).code == 2);
  CHECK(invoke({"frobnicate"}).code == 2);
  CHECK(invoke({"run", "x.json"}).err.find("run needs --out DIR") != std::string::npos);
  CHECK(invoke({"run", "x.json", "--out", "d", "--threads", "zero"}).code == 2);
}

TEST_CASE("run writes the four outputs and they agree with each other") {
  test::TempDir dir;
  const std::string design = write_design(dir, "pillow.json", circle_design(4.0, 0.5));
  const fs::path out = dir.path / "out";
  const CliResult r = invoke({"run", design, "--out", out.string(), "--threads", "2"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.find("create: fit 1:") != std::string::npos);  // progress on stderr
  for (const char* f : {"model.obj", "pattern.json", "pattern.svg", "report.json"}) CHECK(fs::exists(out / f));
  for (const auto& e : fs::directory_iterator(out)) CHECK(e.path().filename().string().front() != '.');  // no temporaries

  const auto verts = obj_vertices(test::read_file(out / "model.obj"));
  // Each fit line names the model's size; the last one is the written model's.
  const size_t last_fit = r.err.rfind("create: fit ");
  REQUIRE(last_fit != std::string::npos);
  const std::string last_line = r.err.substr(last_fit, r.err.find('\n', last_fit) - last_fit);
  CHECK(last_line.find(", " + std::to_string(verts.size()) + " vertices, ") != std::string::npos);
  CHECK(last_line.find(" s (converged)") != std::string::npos);
  const auto pattern = nlohmann::json::parse(test::read_file(out / "pattern.json"));
  CHECK(pattern["format"] == "plushie-pattern");
  CHECK(pattern["units"] == "cm");
  REQUIRE(pattern["patches"].size() == 2);
  // Stretch-only, measured from the files as a user's script would.
  double worst = 0.0;
  for (const auto& p : pattern["patches"]) {
    const auto& uv = p["vertices"];
    const auto& v3 = p["vertex3d"];
    REQUIRE(uv.size() == v3.size());
    for (const auto& t : p["triangles"]) {
      for (int k = 0; k < 3; ++k) {
        const int a = t[k], b = t[(k + 1) % 3];
        const double rest = std::hypot(uv[a][0].get<double>() - uv[b][0].get<double>(),
                                       uv[a][1].get<double>() - uv[b][1].get<double>());
        const auto& pa = verts.at(v3[a].get<int>());
        const auto& pb = verts.at(v3[b].get<int>());
        const double len = std::hypot(pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]);
        worst = std::max(worst, len / rest - 1.0);
      }
    }
    // The outer boundary runs counter-clockwise.
    const auto& loop = p["boundary"][0];
    double area = 0;
    for (size_t i = 0; i < loop.size(); ++i) {
      const auto& q0 = uv[loop[i].get<int>()];
      const auto& q1 = uv[loop[(i + 1) % loop.size()].get<int>()];
      area += q0[0].get<double>() * q1[1].get<double>() - q1[0].get<double>() * q0[1].get<double>();
    }
    CHECK(area > 0);
  }
  CHECK(worst <= 0.03 + 1e-5);  // the contract's 3%, plus the files' rounding (pattern.json to 1e-6 cm)
  // Seams: both sides equally long and sewing the same 3D vertices.
  REQUIRE(pattern["seams"].size() >= 1);
  for (const auto& s : pattern["seams"]) {
    double len[2] = {0, 0};
    std::vector<int> ids[2];
    for (int side = 0; side < 2; ++side) {
      const auto& p = pattern["patches"][s["sides"][side]["patch"].get<int>()];
      const auto& vs = s["sides"][side]["vertices"];
      for (size_t i = 0; i < vs.size(); ++i) {
        ids[side].push_back(p["vertex3d"][vs[i].get<int>()]);
        if (i == 0) continue;
        const auto& a = p["vertices"][vs[i - 1].get<int>()];
        const auto& b = p["vertices"][vs[i].get<int>()];
        len[side] += std::hypot(a[0].get<double>() - b[0].get<double>(), a[1].get<double>() - b[1].get<double>());
      }
    }
    CHECK(ids[0] == ids[1]);
    CHECK(std::abs(len[0] - len[1]) <= 0.01 * std::max(len[0], len[1]));
  }
  const auto report = nlohmann::json::parse(test::read_file(out / "report.json"));
  CHECK(report["ops"][0]["name"] == "create");
  CHECK(report["ops"][0]["converged"] == true);
  // The gap to the stroke as drawn beside the gap to the cleaned target: both there, near each other.
  const auto& fit_error = report["ops"][0]["fit_error"];
  const auto& input_error = report["ops"][0]["input_error"];
  REQUIRE(input_error.is_object());
  CHECK(input_error["mean"].get<double>() > 0.0);
  CHECK(std::abs(input_error["mean"].get<double>() - fit_error["mean"].get<double>()) < 0.05);
  CHECK(input_error["max"].get<double>() >= 0.5 * fit_error["max"].get<double>());
  CHECK(report["model"]["vertices"].get<size_t>() == verts.size());
  CHECK(report["model"]["max_stretch"].get<double>() == doctest::Approx(worst).epsilon(0.01));
  const std::string svg = test::read_file(out / "pattern.svg");
  CHECK(svg.find("cm\" height=\"") != std::string::npos);
}

TEST_CASE("the same design gives the same model for 1 and 2 threads" * doctest::test_suite("concurrent")) {
  test::TempDir dir;
  const std::string design = write_design(dir, "d.json", circle_design(3.0, 0.3));
  REQUIRE(invoke({"run", design, "--out", (dir.path / "a").string(), "--threads", "1"}).code == 0);
  REQUIRE(invoke({"run", design, "--out", (dir.path / "b").string(), "--threads", "2"}).code == 0);
  CHECK(test::read_file(dir.path / "a" / "model.obj") == test::read_file(dir.path / "b" / "model.obj"));
  CHECK(test::read_file(dir.path / "a" / "pattern.json") == test::read_file(dir.path / "b" / "pattern.json"));
}

TEST_CASE("bad designs exit with 2, one clear line, and leave the output folder as it was") {
  test::TempDir dir;
  const fs::path out = dir.path / "out";
  fs::create_directories(out);
  std::ofstream(out / "model.obj") << "previous result";
  struct Case {
    std::string name, text, expect;
  };
  const std::vector<Case> cases = {
      {"open.json", R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[1,1],[2,1.5],[3,1.7],[4,1.8],[5,1.8],[6,1.7],[7,1.5],[8,1]]}]})",
       "op 0 (create): the stroke is not closed"},
      {"eight.json", R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[2,2],[4,0],[6,-2],[8,0],[6,2],[4,0],[2,-2]]}]})",
       "op 0 (create): the stroke crosses itself"},
      {"two.json", R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[1,1]]}]})", "fewer than three points"},
      {"nan.json", R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[NaN,1],[1,0]]}]})", "malformed JSON"},
      {"huge.json", R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[1e300,1],[1,0]]}]})", "outside the limit"},
      {"unknown.json", R"({"plushie":1,"ops":[{"op":"teleport"}]})", "op 0 (teleport): unknown operation"},
      {"broken.json", R"({"plushie":1,"ops":[{"op":"create","stroke":[[0,0],[1,)", "malformed JSON"},
      {"noops.json", R"({"plushie":1,"ops":[]})", "$.ops: empty"},
      {"opnum.json", R"({"plushie":1,"ops":[{"op":5}]})", "$.ops[0].op: not a string"},
      {"second.json", R"({"plushie":1,"edge_length":0.5,"ops":[{"op":"create","stroke":[[0,0],[4,0],[4,4],[0,4]]},{"op":"create","stroke":[[0,0],[4,0],[4,4],[0,4]]}]})",
       "op 1 (create): create needs an empty canvas"},
  };
  for (const auto& c : cases) {
    CAPTURE(c.name);
    const std::string path = write_design(dir, c.name, c.text);
    const CliResult r = invoke({"run", path, "--out", out.string()});
    CHECK(r.code == 2);
    CHECK(r.err.find(path + ": ") != std::string::npos);
    CHECK(r.err.find(c.expect) != std::string::npos);
    CHECK(r.err.back() == '\n');
    const std::string last = r.err.substr(r.err.rfind('\n', r.err.size() - 2) + 1);
    CHECK(last.find(c.expect) != std::string::npos);  // the error is the last line, on its own
    CHECK(test::read_file(out / "model.obj") == "previous result");
    CHECK_FALSE(fs::exists(out / "pattern.json"));
  }
  const CliResult missing = invoke({"run", (dir.path / "nope.json").string(), "--out", out.string()});
  CHECK(missing.code == 2);
  CHECK(missing.err.find("nope.json: cannot read the file") != std::string::npos);
}

TEST_CASE("output folder and solver options are checked before any work") {
  test::TempDir dir;
  const std::string design = write_design(dir, "d.json", circle_design(3.0, 0.8));
  std::ofstream(dir.path / "afile") << "x";
  const CliResult file = invoke({"run", design, "--out", (dir.path / "afile").string()});
  CHECK(file.code == 2);
  CHECK(file.err.find("exists and is not a folder") != std::string::npos);
  CHECK(test::read_file(dir.path / "afile") == "x");
  const CliResult bad = invoke({"run", design, "--out", (dir.path / "o").string(), "--solver", "magic"});
  CHECK(bad.code == 2);
  CHECK(bad.err.find("unknown solver \"magic\"") != std::string::npos);
  const CliResult tf = invoke({"run", design, "--out", (dir.path / "tf").string(), "--solver", "tension-field"});
  INFO(tf.err);
  CHECK(tf.code == 0);
  const auto report = nlohmann::json::parse(test::read_file(dir.path / "tf" / "report.json"));
  CHECK(report["model"]["max_stretch"].get<double>() < 0.02);
  const CliResult admm = invoke({"run", design, "--out", (dir.path / "admm").string(), "--solver", "admm"});
  INFO(admm.err);
  CHECK(admm.code == 0);
  const auto admm_report = nlohmann::json::parse(test::read_file(dir.path / "admm" / "report.json"));
  CHECK(admm_report["ops"][0]["converged"] == true);
  CHECK(admm_report["model"]["max_stretch"].get<double>() < 0.01);  // balloon film: the limit is held
}

TEST_CASE("demo runs the shipped bear cub end to end: its body, ears, arms, legs and flat bottom") {
  test::TempDir dir;
  const CliResult r = invoke({"demo", "--out", (dir.path / "demo").string()});
  INFO(r.err);
  CHECK(r.code == 0);
  const auto report = nlohmann::json::parse(test::read_file(dir.path / "demo" / "report.json"));
  REQUIRE(report["ops"].size() == 8);
  for (const auto& op : report["ops"]) CHECK(op["converged"] == true);
  const auto pattern = nlohmann::json::parse(test::read_file(dir.path / "demo" / "pattern.json"));
  CHECK(pattern["marks"].size() >= 2);  // where the ears are sewn on
  CHECK(report["model"]["max_stretch"].get<double>() < 0.035);
}

namespace {

// Runs a shell command; its exit status.
int shell(const std::string& cmd) { return std::system((cmd + " >/dev/null 2>&1").c_str()); }

struct Ppm {
  int width = 0, height = 0;
  std::string pixels;  // RGB
};
Ppm read_ppm(const fs::path& p) {
  std::istringstream in(test::read_file(p));
  std::string magic;
  int maxval = 0;
  Ppm img;
  in >> magic >> img.width >> img.height >> maxval;
  in.get();
  img.pixels.assign(std::istreambuf_iterator<char>(in), {});
  return img;
}

}  // namespace

TEST_CASE("run writes a printable PDF: every page renders, at true scale, with the 10 cm square") {
  REQUIRE_MESSAGE(shell("command -v pdftoppm") == 0, "pdftoppm (poppler-utils, installed by tools/deps.sh) is needed");
  test::TempDir dir;
  const std::string design = write_design(dir, "pillow.json", circle_design(4.0, 0.5));
  const fs::path out = dir.path / "out";
  const CliResult r = invoke({"run", design, "--out", out.string()});
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.find("printable pattern: 2 pieces") != std::string::npos);
  for (const char* f : {"pattern.pdf", "pattern.svg", "pattern.png", "sewing-guide.txt", "sewing-guide.json"})
    CHECK(fs::exists(out / f));
  const std::string pdf = test::read_file(out / "pattern.pdf");
  CHECK(pdf.rfind("%PDF-", 0) == 0);
  CHECK(pdf.find("/MediaBox [ 0 0 595.275591 841.889764 ]") != std::string::npos);  // A4 in points

  // Every page renders.
  REQUIRE(shell("pdftoppm -r 10 '" + (out / "pattern.pdf").string() + "' '" + (dir.path / "low").string() + "'") == 0);
  int pages = 0;
  for (const auto& e : fs::directory_iterator(dir.path))
    if (e.path().filename().string().rfind("low-", 0) == 0) ++pages;
  CHECK(pages >= 2);  // the pieces, then the sewing guide

  // At 127 dpi a centimetre is 50 pixels: the test square's fill spans 500 of them on each page.
  for (int page = 1; page <= pages; ++page) {
    CAPTURE(page);
    const std::string n = std::to_string(page);
    const std::string base = (dir.path / ("p" + n)).string();
    std::ostringstream cmd;
    cmd << "pdftoppm -r 127 -f " << n << " -l " << n << " -singlefile '" << (out / "pattern.pdf").string() << "' '"
        << base << "'";
    REQUIRE(shell(cmd.str()) == 0);
    const Ppm img = read_ppm(base + ".ppm");
    CHECK(std::abs(img.width - 1050) <= 1);  // 21 cm
    int x0 = img.width, x1 = -1, y0 = img.height, y1 = -1;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const auto* px = reinterpret_cast<const unsigned char*>(img.pixels.data()) + 3 * (size_t(y) * img.width + x);
        if (std::abs(px[0] - 237) <= 2 && std::abs(px[1] - 245) <= 2 && px[2] >= 253) {
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
        }
      }
    CHECK(x1 - x0 + 1 == doctest::Approx(500).epsilon(0.006));
    CHECK(y1 - y0 + 1 == doctest::Approx(500).epsilon(0.006));
  }
  const auto guide = nlohmann::json::parse(test::read_file(out / "sewing-guide.json"));
  CHECK(guide["steps"].size() == 2);
  CHECK(guide["estimated_minutes"].get<double>() > 0);
}

TEST_CASE("print writes only the printable outputs, in the paper size and units asked for") {
  test::TempDir dir;
  const std::string design = write_design(dir, "pillow.json", circle_design(4.0, 0.5));
  const fs::path out = dir.path / "out";
  const CliResult r = invoke({"print", design, "--out", out.string(), "--page", "letter", "--units", "in",
                              "--allowance", "1.0", "--connectors"});
  INFO(r.err);
  REQUIRE(r.code == 0);
  CHECK(fs::exists(out / "pattern.pdf"));
  CHECK_FALSE(fs::exists(out / "model.obj"));
  CHECK_FALSE(fs::exists(out / "report.json"));
  CHECK(test::read_file(out / "pattern.pdf").find("/MediaBox [ 0 0 612 792 ]") != std::string::npos);
  CHECK(test::read_file(out / "sewing-guide.txt").find(" in") != std::string::npos);
  CHECK(r.err.find("seam allowance 0.39 in") != std::string::npos);

  // Bad print options exit with 2 and leave the folder as it was.
  const fs::path keep = dir.path / "keep";
  fs::create_directories(keep);
  CHECK(invoke({"print", design, "--out", keep.string(), "--allowance", "-1"}).code == 2);
  CHECK(invoke({"print", design, "--out", keep.string(), "--page", "A3"}).code == 2);
  const std::string bad = write_design(
      dir, "bad.json",
      R"({"plushie":1,"edge_length":0.5,"ops":[{"op":"create","stroke":[[0,0],[4,0],[4,4],[0,4]]}],"print":{"page":"A3"}})");
  const CliResult b = invoke({"run", bad, "--out", keep.string()});
  CHECK(b.code == 2);
  CHECK(b.err.find("$.print.page") != std::string::npos);
  const std::string far = write_design(
      dir, "far.json",
      R"({"plushie":1,"edge_length":0.5,"ops":[{"op":"create","stroke":[[0,0],[4,0],[4,4],[0,4]]}],"print":{"positions":[{"patch":0,"x":50,"y":1}]}})");
  const CliResult f = invoke({"run", far, "--out", keep.string()});
  CHECK(f.code == 2);
  CHECK(f.err.find("$.print.positions[0]") != std::string::npos);
  CHECK(fs::is_empty(keep));
}
