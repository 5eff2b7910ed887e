// The sewing plan: in which order to sew the seams, where to leave the stuffing opening, how long it takes.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "engine/print/print.hpp"

namespace plushie::print {

namespace {

Polyline2 side_path(const Pattern& pattern, const SeamSide& side) {
  const Patch& p = pattern.patch(side.patch);
  Polyline2 path;
  for (int32_t v : side.vertices) path.push_back(p.uv(v));
  return path;
}

std::string minutes_text(double minutes) {
  const int total = static_cast<int>(std::lround(minutes / 5.0) * 5);
  std::ostringstream s;
  if (total >= 60) s << total / 60 << " h " << total % 60 << " min";
  else s << total << " min";
  return s.str();
}

}  // namespace

double estimate_minutes(int pieces, int darts, double seam_cm, double opening_cm, double attach_cm) {
  // Hand sewing by a beginner: preparing the print 5 min; cutting and pinning 4 min a piece; 2 min a dart;
  // a backstitch at 1.5 cm a minute; turning and stuffing 15 min; a ladder stitch closing the opening, and
  // sewing a thin part on along its mark, at 1 cm a minute.
  return 5.0 + 4.0 * pieces + 2.0 * darts + seam_cm / 1.5 + 15.0 + opening_cm / 1.0 + attach_cm / 1.0;
}

SewingPlan plan_sewing(const Model& model) {
  const Pattern& pattern = model.pattern;
  SewingPlan plan;
  plan.pieces = static_cast<int>(pattern.patches.size());

  std::map<std::string, double> part_area;
  for (const auto& p : pattern.patches) part_area[p.part] += std::abs(p.area());
  auto part_of = [&](int32_t patch) { return pattern.patch(patch).part; };
  std::string main_part;
  for (const auto& [name, area] : part_area)
    if (main_part.empty() || area > part_area[main_part]) main_part = name;

  std::set<int32_t> attached;  // thin parts' base vertices
  for (const Attachment& a : model.attachments) attached.insert(a.vertex);
  auto all_attached = [&](const SeamSide& side) {
    const Patch& p = pattern.patch(side.patch);
    for (int32_t v : side.vertices)
      if (!attached.count(p.vertex3d(v))) return false;
    return !side.vertices.empty();
  };
  std::vector<SewingStep> steps;
  for (const auto& s : pattern.seams) {
    SewingStep st;
    st.seam_id = s.id;
    st.kind = s.kind;
    st.patches = {s.sides[0].patch, s.sides[1].patch};
    st.part = part_of(st.patches[0]);
    st.base = s.kind == SeamKind::Seam && all_attached(s.sides[0]) && all_attached(s.sides[1]);
    st.attaches = s.kind == SeamKind::Seam && part_of(st.patches[0]) != part_of(st.patches[1]);
    st.length = 0.5 * (pattern.side_length(s.sides[0]) + pattern.side_length(s.sides[1]));
    steps.push_back(st);
  }

  // The stuffing opening: on a long seam that closes the main part, at its lowest stretch in the sewn toy
  // (the bottom, away from the face, which looks forward and sits high).
  const Seam* best = nullptr;
  double best_height = INFINITY;
  std::array<double, 2> best_range{0, 0};
  double longest = 0, part_seams = 0;
  for (const auto& st : steps)
    if (st.kind == SeamKind::Seam && !st.attaches && part_of(st.patches[0]) == main_part) {
      longest = std::max(longest, st.length);
      part_seams += st.length;
    }
  const double want = std::clamp(0.12 * part_seams, 3.0, 12.0);
  for (const auto& s : pattern.seams) {
    const auto& st = *std::find_if(steps.begin(), steps.end(), [&](const SewingStep& x) { return x.seam_id == s.id; });
    if (st.kind != SeamKind::Seam || st.attaches || st.base || part_of(st.patches[0]) != main_part) continue;
    if (st.length < 0.5 * longest || s.sides[0].vertices.size() < 3) continue;
    const Polyline2 path = side_path(pattern, s.sides[0]);
    const std::vector<double> at = cumulative_lengths(path);
    const double total = at.back();
    const double len = std::min(want, 0.6 * total);
    const double keep = std::min(1.5, 0.2 * total);  // stay clear of the seam's ends, where others meet
    const Patch& patch = pattern.patch(s.sides[0].patch);
    for (size_t i = 0; i < path.size(); ++i) {
      if (at[i] < keep || at[i] + len > total - keep) continue;
      double height = 0;
      int count = 0;
      for (size_t j = i; j < path.size() && at[j] <= at[i] + len; ++j) {
        height += model.world(patch.vertex3d(s.sides[0].vertices[j])).y();
        ++count;
      }
      height /= count;
      if (height < best_height - 1e-9) {
        best_height = height;
        best = &s;
        best_range = {at[i] / total, (at[i] + len) / total};
      }
    }
  }
  if (best) {
    plan.opening_seam = best->id;
    plan.opening = best_range;
    const double l = 0.5 * (pattern.side_length(best->sides[0]) + pattern.side_length(best->sides[1]));
    plan.opening_length = (best_range[1] - best_range[0]) * l;
  }

  // Darts first, then the seams that close each part (smaller parts first), then those that attach
  // parts, and the seam with the opening last.
  // Thin parts' bases come after everything: each part is sewn on by hand once the body is stuffed.
  auto rank = [&](const SewingStep& st) {
    if (st.base) return std::make_tuple(4, 0.0, st.seam_id);
    if (st.seam_id == plan.opening_seam) return std::make_tuple(3, 0.0, st.seam_id);
    if (st.kind == SeamKind::Dart) return std::make_tuple(0, 0.0, st.seam_id);
    if (st.attaches) return std::make_tuple(2, 0.0, st.seam_id);
    return std::make_tuple(1, part_area[part_of(st.patches[0])], st.seam_id);
  };
  std::stable_sort(steps.begin(), steps.end(), [&](const SewingStep& a, const SewingStep& b) { return rank(a) < rank(b); });
  for (auto& st : steps) {
    st.opening = st.seam_id == plan.opening_seam;
    if (st.base) plan.attach_length += st.length;
    else plan.seam_length += st.length;
    if (st.kind == SeamKind::Dart) ++plan.darts;
  }
  plan.steps = std::move(steps);
  plan.minutes = estimate_minutes(plan.pieces, plan.darts, plan.seam_length, plan.opening_length, plan.attach_length);
  return plan;
}

namespace {
// Wraps a line at spaces to at most `width` characters; continuation lines keep its indentation.
void push_wrapped(std::vector<std::string>& out, const std::string& line, size_t width = 88) {
  const size_t indent = std::min(line.find_first_not_of(' '), line.size());
  const std::string pad(indent + 3, ' ');
  std::string rest = line;
  while (rest.size() > width) {
    size_t cut = rest.rfind(' ', width);
    if (cut == std::string::npos || cut <= pad.size()) cut = width;
    out.push_back(rest.substr(0, cut));
    rest = pad + rest.substr(rest[cut] == ' ' ? cut + 1 : cut);
  }
  out.push_back(rest);
}
}  // namespace

std::vector<std::string> sewing_guide_lines(const SewingPlan& plan, const Pattern& pattern, Units units) {
  std::vector<std::string> lines = sewing_guide_lines_unwrapped(plan, pattern, units);
  std::vector<std::string> out;
  for (const auto& l : lines) push_wrapped(out, l);
  return out;
}

std::vector<std::string> sewing_guide_lines_unwrapped(const SewingPlan& plan, const Pattern& pattern, Units units) {
  std::vector<std::string> out;
  auto name = [&](int32_t id) { return pattern.patch(id).name; };
  out.push_back("How to sew it");
  out.push_back("");
  out.push_back("1. Print the pattern at 100% (\"actual size\", no fitting to the page) and check that the");
  out.push_back("   test square on every page measures 10 cm on each side.");
  out.push_back("2. Cut out the " + std::to_string(plan.pieces) + " pieces along their solid cut lines:");
  for (const auto& p : pattern.patches)
    out.push_back("     - " + p.name + ": cut 1, pattern laid on the right side of the fabric, grain arrow along the weave");
  out.push_back("   Snip the small notches; they show where the pieces meet.");
  out.push_back("3. Sew along the dashed lines, right sides of the fabric together, in this order:");
  int n = 0;
  bool any_base = false;
  for (const auto& st : plan.steps) {
    if (st.base) {
      any_base = true;
      continue;
    }
    std::ostringstream line;
    line << "     " << ++n << ". ";
    if (st.kind == SeamKind::Dart) line << "dart " << st.seam_id << " on " << name(st.patches[0]);
    else line << "seam " << st.seam_id << ": " << name(st.patches[0]) << " to " << name(st.patches[1])
              << (st.attaches ? " (attaches a part)" : "");
    line << ", " << format_length(st.length, units);
    if (st.opening) line << "; leave the marked opening (" << format_length(plan.opening_length, units) << ") unsewn";
    out.push_back(line.str());
  }
  int step = 4;
  if (plan.opening_seam >= 0) {
    out.push_back(std::to_string(step++) + ". Turn the toy right side out through the opening and stuff it firmly.");
    out.push_back(std::to_string(step++) + ". Close the opening by hand with a ladder stitch.");
  } else {
    out.push_back(std::to_string(step++) + ". Stuff the toy and close the last seam by hand.");
  }
  if (any_base) {
    out.push_back(std::to_string(step++) + ". Sew each thin part on by hand. Its base (the seam below) was left open: turn the "
                  "part right side out through it, stuff it lightly, turn the base's allowance in, and ladder-stitch it along "
                  "its mark (the dotted line) on the body:");
    for (const auto& st : plan.steps)
      if (st.base)
        out.push_back("     - " + st.part + ": seam " + std::to_string(st.seam_id) + ", " + format_length(st.length, units));
  }
  out.push_back("");
  std::ostringstream t;
  t << "Seams: " << format_length(plan.seam_length, units) << " in all";
  if (any_base) t << ", and " << format_length(plan.attach_length, units) << " of parts sewn on";
  t << ". About " << minutes_text(plan.minutes)
    << " by hand (5 + 4 per piece + 2 per dart + 1 min per 1.5 cm of seam + 15 to stuff + 1 min per cm of opening"
    << (any_base ? " and of parts sewn on" : "") << ").";
  out.push_back(t.str());
  return out;
}

std::string sewing_guide_json(const SewingPlan& plan, const Pattern& pattern) {
  nlohmann::json j;
  j["format"] = "plushie-sewing-guide";
  j["version"] = 1;
  j["units"] = "cm";
  j["pieces"] = nlohmann::json::array();
  for (const auto& p : pattern.patches)
    j["pieces"].push_back({{"patch", p.id}, {"name", p.name}, {"part", p.part}, {"cut", 1}, {"mirrored", false}});
  j["steps"] = nlohmann::json::array();
  int n = 0;
  for (const auto& st : plan.steps)
    j["steps"].push_back({{"order", ++n},
                          {"seam", st.seam_id},
                          {"kind", st.kind == SeamKind::Dart ? "dart" : "seam"},
                          {"action", st.kind == SeamKind::Dart ? "dart" : st.base ? "attach-by-hand" : st.attaches ? "attach" : "close"},
                          {"part", st.part},
                          {"patches", {st.patches[0], st.patches[1]}},
                          {"length_cm", std::round(st.length * 100) / 100},
                          {"opening", st.opening}});
  if (plan.opening_seam >= 0)
    j["opening"] = {{"seam", plan.opening_seam},
                    {"from", std::round(plan.opening[0] * 1e4) / 1e4},
                    {"to", std::round(plan.opening[1] * 1e4) / 1e4},
                    {"length_cm", std::round(plan.opening_length * 100) / 100}};
  else
    j["opening"] = nullptr;
  j["seam_length_cm"] = std::round(plan.seam_length * 100) / 100;
  j["attach_length_cm"] = std::round(plan.attach_length * 100) / 100;
  j["estimated_minutes"] = std::round(plan.minutes);
  j["estimate_formula"] =
      "5 + 4 * pieces + 2 * darts + seam_length_cm / 1.5 + 15 + opening_cm / 1.0 + attach_length_cm / 1.0 (hand sewing, minutes)";
  return j.dump(1);
}

}  // namespace plushie::print
