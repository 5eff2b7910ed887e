#include "engine/io/export.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/geom/polyline.hpp"

namespace plushie {

namespace {

std::string num(double v, int digits = 6) {
  std::ostringstream s;
  s.precision(digits);
  s << v;
  return s.str();
}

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
  return j.dump(1);
}

std::string pattern_svg(const Model& model) {
  // Lay the patches out left to right, 2 cm apart, at 1:1 scale (user units are cm).
  const double margin = 2.0;
  struct Placed {
    const Patch* patch;
    Eigen::Vector2d offset;
  };
  std::vector<Placed> placed;
  double x = margin, height = 0.0;
  for (const auto& p : model.pattern.patches) {
    Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
    for (int32_t i = 0; i < p.num_vertices(); ++i) {
      lo = lo.cwiseMin(p.uv(i));
      hi = hi.cwiseMax(p.uv(i));
    }
    if (p.num_vertices() == 0) continue;
    // SVG's y grows downwards: flip v so the pattern reads as seen from the fabric's right side.
    placed.push_back({&p, Eigen::Vector2d(x - lo.x(), margin + hi.y())});
    x += (hi.x() - lo.x()) + margin;
    height = std::max(height, hi.y() - lo.y());
  }
  const double width = std::max(x, 2 * margin), total_h = height + 2 * margin;
  auto to_svg = [](const Placed& pl, const Eigen::Vector2d& uv) {
    return Eigen::Vector2d(uv.x() + pl.offset.x(), pl.offset.y() - uv.y());
  };
  std::ostringstream out;
  out << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(width) << "cm\" height=\"" << num(total_h)
      << "cm\" viewBox=\"0 0 " << num(width) << ' ' << num(total_h) << "\">\n"
      << "<title>plushie pattern, 1:1, cm</title>\n";
  const double font = 0.6;
  for (const auto& pl : placed) {
    const Patch& p = *pl.patch;
    out << "<g id=\"patch-" << p.id << "\">\n<path fill=\"#fff8ee\" stroke=\"#000\" stroke-width=\"0.05\" "
        << "fill-rule=\"evenodd\" d=\"";
    Eigen::Vector2d centroid(0, 0);
    int count = 0;
    for (const auto& loop : p.boundary_loops()) {
      for (size_t k = 0; k < loop.size(); ++k) {
        const Eigen::Vector2d q = to_svg(pl, p.uv(loop[k]));
        out << (k == 0 ? 'M' : 'L') << num(q.x()) << ' ' << num(q.y()) << ' ';
        centroid += q;
        ++count;
      }
      out << "Z ";
    }
    out << "\"/>\n";
    if (count) centroid /= count;
    out << "<text x=\"" << num(centroid.x()) << "\" y=\"" << num(centroid.y()) << "\" font-size=\"" << font
        << "\" text-anchor=\"middle\" font-family=\"sans-serif\">" << p.name << " (" << p.id << ")</text>\n</g>\n";
  }
  // Seam numbers: the same number on both sides, placed just inside the patch at the side's middle.
  for (const auto& s : model.pattern.seams) {
    for (const auto& side : s.sides) {
      const Placed* pl = nullptr;
      for (const auto& c : placed)
        if (c.patch->id == side.patch) pl = &c;
      if (!pl || side.vertices.size() < 2) continue;
      const Patch& p = *pl->patch;
      const size_t mid = side.vertices.size() / 2;
      const Eigen::Vector2d a = p.uv(side.vertices[mid - 1]), b = p.uv(side.vertices[mid]);
      Eigen::Vector2d t = (b - a);
      if (t.norm() > 0) t.normalize();
      // Place the number just inside the patch (a side may run either way round the outline).
      const auto loops = p.boundary_loops();
      Polyline2 outline;
      for (int32_t v : loops.at(0)) outline.push_back(p.uv(v));
      Eigen::Vector2d inward(-t.y(), t.x());
      if (!point_in_polygon(0.5 * (a + b) + 1.2 * font * inward, outline)) inward = -inward;
      const Eigen::Vector2d q = to_svg(*pl, 0.5 * (a + b) + 1.2 * font * inward);
      out << "<text class=\"seam\" x=\"" << num(q.x()) << "\" y=\"" << num(q.y()) << "\" font-size=\"" << font
          << "\" text-anchor=\"middle\" font-family=\"sans-serif\" fill=\"#b00\">" << s.id << "</text>\n";
    }
  }
  out << "</svg>\n";
  return out.str();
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

void write_outputs(const std::filesystem::path& dir, const Model& model, const std::vector<OpReport>& reports) {
  write_files_atomically(dir, {{"model.obj", model_obj(model)},
                               {"pattern.json", pattern_json(model)},
                               {"pattern.svg", pattern_svg(model)},
                               {"report.json", report_json(model, reports)}});
}

}  // namespace plushie
