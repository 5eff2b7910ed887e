#include "engine/io/export.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/marks.hpp"
#include "engine/geom/polyline.hpp"

namespace plushie {

namespace {

// Rounds for JSON so that outputs stay readable and stable.
double rounded(double v, double per_unit = 1e6) { return std::round(v * per_unit) / per_unit; }

}  // namespace

std::string model_obj(const Model& model) {
  std::ostringstream out;
  out << "# plushie simulated model, cm\n";
  out.precision(9);
  for (int32_t v = 0; v < model.mesh.num_vertices(); ++v) {
    const Eigen::Vector3d w = model.world(v);
    out << "v " << w.x() << ' ' << w.y() << ' ' << w.z() << '\n';
  }
  for (const auto& p : model.pattern.patches) {
    out << "g patch-" << p.id << '\n';
    for (const auto& t : p.triangles())
      out << "f " << p.vertex3d(t[0]) + 1 << ' ' << p.vertex3d(t[1]) + 1 << ' ' << p.vertex3d(t[2]) + 1 << '\n';
  }
  return out.str();
}

std::string pattern_json(const Model& model) {
  nlohmann::json j;
  j["format"] = "plushie-pattern";
  j["version"] = 1;
  j["units"] = "cm";
  j["patches"] = nlohmann::json::array();
  for (const auto& p : model.pattern.patches) {
    nlohmann::json pj;
    pj["id"] = p.id;
    pj["name"] = p.name;
    pj["part"] = p.part;
    auto& verts = pj["vertices"] = nlohmann::json::array();
    auto& v3 = pj["vertex3d"] = nlohmann::json::array();
    for (int32_t i = 0; i < p.num_vertices(); ++i) {
      verts.push_back({rounded(p.uv(i).x()), rounded(p.uv(i).y())});
      v3.push_back(p.vertex3d(i));
    }
    auto& tris = pj["triangles"] = nlohmann::json::array();
    for (const auto& t : p.triangles()) tris.push_back({t[0], t[1], t[2]});
    pj["boundary"] = p.boundary_loops();
    j["patches"].push_back(std::move(pj));
  }
  j["seams"] = nlohmann::json::array();
  for (const auto& s : model.pattern.seams) {
    nlohmann::json sj;
    sj["id"] = s.id;
    sj["kind"] = s.kind == SeamKind::Dart ? "dart" : "seam";
    for (const auto& side : s.sides) sj["sides"].push_back({{"patch", side.patch}, {"vertices", side.vertices}});
    j["seams"].push_back(std::move(sj));
  }
  j["marks"] = nlohmann::json::array();
  for (const Mark& m : attachment_marks(model)) {
    nlohmann::json points = nlohmann::json::array();
    for (const auto& q : m.points) points.push_back({rounded(q.x()), rounded(q.y())});
    j["marks"].push_back({{"patch", m.patch}, {"kind", m.kind}, {"part", m.part}, {"points", std::move(points)}});
  }
  return j.dump(1);
}

std::string report_json(const Model& model, const std::vector<OpReport>& reports) {
  nlohmann::json j;
  j["ops"] = nlohmann::json::array();
  for (size_t i = 0; i < reports.size(); ++i) {
    const auto& r = reports[i];
    nlohmann::json o = {{"index", i},
                        {"name", r.name},
                        {"converged", r.converged},
                        {"iterations", r.iterations},
                        {"cycles", r.cycles},
                        {"wall_ms", rounded(r.wall_ms, 100)},
                        {"fit_error", {{"mean", rounded(r.error_mean)}, {"max", rounded(r.error_max)}}}};
    if (r.input_error_mean >= 0)
      o["input_error"] = {{"mean", rounded(r.input_error_mean)}, {"max", rounded(r.input_error_max)}};
    if (!r.note.empty()) o["note"] = r.note;
    j["ops"].push_back(std::move(o));
  }
  const SimMesh& m = model.mesh;
  j["model"] = {{"vertices", m.num_vertices()},
                {"faces", m.num_faces()},
                {"edges", m.num_edges()},
                {"patches", model.pattern.patches.size()},
                {"seams", model.pattern.seams.size()},
                {"edge_length", rounded(model.edge_length)},
                {"max_stretch", rounded(m.max_stretch())},
                {"max_seam_mismatch", rounded(model.pattern.max_seam_mismatch())},
                {"volume_cm3", rounded(m.volume(), 1e3)}};
  return j.dump(1);
}

void write_files_atomically(const std::filesystem::path& dir,
                            const std::vector<std::pair<std::string, std::string>>& files) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  std::vector<fs::path> temps;
  auto cleanup = [&] {
    std::error_code ec;
    for (const auto& t : temps) fs::remove(t, ec);
  };
  const std::string tag = ".tmp-" + std::to_string(::getpid());
  for (const auto& [name, content] : files) {
    const fs::path tmp = dir / ("." + name + tag);
    temps.push_back(tmp);
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    out.flush();
    if (!out) {
      cleanup();
      throw std::runtime_error("cannot write " + tmp.string());
    }
  }
  for (size_t i = 0; i < files.size(); ++i) {
    std::error_code ec;
    fs::rename(temps[i], dir / files[i].first, ec);
    if (ec) {
      cleanup();
      throw std::runtime_error("cannot move " + temps[i].string() + " into place: " + ec.message());
    }
  }
}

void write_outputs(const std::filesystem::path& dir, const Model& model, const std::vector<OpReport>& reports,
                   std::vector<std::pair<std::string, std::string>> more) {
  std::vector<std::pair<std::string, std::string>> files{{"model.obj", model_obj(model)},
                                                         {"pattern.json", pattern_json(model)},
                                                         {"report.json", report_json(model, reports)}};
  for (auto& f : more) files.push_back(std::move(f));
  write_files_atomically(dir, files);
}

}  // namespace plushie
