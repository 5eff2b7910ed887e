// Print options: paper sizes, the design file's "print" object, length labels.
#include <cmath>
#include <iomanip>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/op/params.hpp"
#include "engine/print/print.hpp"

namespace plushie::print {

PageFormat page_format(PageSize size) {
  switch (size) {
    case PageSize::Letter: return {"Letter", 21.59, 27.94};
    case PageSize::A4: break;
  }
  return {"A4", 21.0, 29.7};
}

std::string format_length(double cm, Units units) {
  std::ostringstream s;
  s << std::fixed;
  if (units == Units::Inch) s << std::setprecision(2) << cm / 2.54 << " in";
  else s << std::setprecision(1) << cm << " cm";
  return s.str();
}

PrintOptions read_print_options(const nlohmann::json& j, const std::string& path, PrintOptions o) {
  if (j.is_null()) return o;
  if (!j.is_object()) throw InputError(path + ": not an object");
  params::check_fields(j, {"page", "units", "allowance", "notch_spacing", "connectors", "positions"}, path);
  if (auto it = j.find("page"); it != j.end()) {
    const std::string v = it->is_string() ? it->get<std::string>() : "";
    if (v == "A4" || v == "a4") o.page = PageSize::A4;
    else if (v == "Letter" || v == "letter") o.page = PageSize::Letter;
    else throw InputError(path + ".page: " + it->dump() + " is not a paper size (\"A4\" or \"Letter\")");
  }
  if (auto it = j.find("units"); it != j.end()) {
    const std::string v = it->is_string() ? it->get<std::string>() : "";
    if (v == "cm") o.units = Units::Cm;
    else if (v == "in") o.units = Units::Inch;
    else throw InputError(path + ".units: " + it->dump() + " is not a unit (\"cm\" or \"in\")");
  }
  o.allowance = params::read_number(j, "allowance", path, 0.0, kMaxAllowance, o.allowance);
  o.notch_spacing = params::read_number(j, "notch_spacing", path, 1.0, 100.0, o.notch_spacing);
  if (auto it = j.find("connectors"); it != j.end()) {
    if (!it->is_boolean()) throw InputError(path + ".connectors: not true or false");
    o.connectors = it->get<bool>();
  }
  if (auto it = j.find("positions"); it != j.end()) {
    if (!it->is_array()) throw InputError(path + ".positions: not a list");
    if (it->size() > 10000) throw InputError(path + ".positions: more than 10000 entries");
    for (size_t k = 0; k < it->size(); ++k) {
      const auto& e = (*it)[k];
      const std::string p = path + ".positions[" + std::to_string(k) + "]";
      if (!e.is_object()) throw InputError(p + ": not an object");
      params::check_fields(e, {"patch", "page", "x", "y", "rotate"}, p);
      ManualPosition m;
      if (!e.contains("patch") || !e["patch"].is_number_integer())
        throw InputError(p + ".patch: missing or not a patch id");
      m.patch = static_cast<int32_t>(params::read_number(e, "patch", p, 0, 1e6, 0));
      m.page = static_cast<int>(params::read_number(e, "page", p, 0, kMaxPages - 1, 0));
      if (e.contains("page") && !e["page"].is_number_integer()) throw InputError(p + ".page: not a whole number");
      m.x = params::read_number(e, "x", p, -1000, 1000, NAN);
      m.y = params::read_number(e, "y", p, -1000, 1000, NAN);
      if (std::isnan(m.x) || std::isnan(m.y)) throw InputError(p + ": needs x and y (cm from the page's top-left)");
      const double r = params::read_number(e, "rotate", p, 0, 270, 0);
      if (r != 0 && r != 90 && r != 180 && r != 270) throw InputError(p + ".rotate: must be 0, 90, 180 or 270");
      m.rotation = static_cast<int>(r);
      for (const auto& prev : o.positions)
        if (prev.patch == m.patch) throw InputError(p + ".patch: patch " + std::to_string(m.patch) + " is placed twice");
      o.positions.push_back(m);
    }
  }
  return o;
}

}  // namespace plushie::print
