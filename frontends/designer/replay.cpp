#include "frontends/designer/replay.hpp"

#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "engine/core/error.hpp"
#include "engine/op/params.hpp"

namespace plushie::designer {

namespace {

constexpr size_t kMaxSteps = 200000;
constexpr double kMaxCoord = 100000.0;

Eigen::Vector2d read_point(const nlohmann::json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number() || !j[1].is_number())
    throw InputError(path + ": not a point [x, y]");
  const double x = j[0].get<double>(), y = j[1].get<double>();
  if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > kMaxCoord || std::abs(y) > kMaxCoord)
    throw InputError(path + ": coordinates must be finite window pixels within +-100000");
  return {x, y};
}

std::vector<Eigen::Vector2d> read_points(const nlohmann::json& j, const std::string& path) {
  if (!j.is_array() || j.empty()) throw InputError(path + ": not a non-empty list of points");
  if (j.size() > kMaxSteps) throw InputError(path + ": more than 200000 points");
  std::vector<Eigen::Vector2d> pts;
  for (size_t i = 0; i < j.size(); ++i) pts.push_back(read_point(j[i], path + "[" + std::to_string(i) + "]"));
  return pts;
}

bool read_flag(const nlohmann::json& j, const char* key, const std::string& path) {
  auto it = j.find(key);
  if (it == j.end()) return false;
  if (!it->is_boolean()) throw InputError(path + "." + key + ": not true or false");
  return it->get<bool>();
}

ReplayStep input_step(const InputEvent& e) {
  ReplayStep st;
  st.event = e;
  return st;
}

ReplayStep step_of(ReplayStep::Kind kind) {
  ReplayStep st;
  st.kind = kind;
  return st;
}

void add_drag(ReplayScript& s, const std::vector<Eigen::Vector2d>& pts, MouseButton b, int mods) {
  InputEvent e;
  e.button = b;
  e.mods = mods;
  e.type = InputEvent::Type::Down;
  e.pos = pts.front();
  s.steps.push_back(input_step(e));
  e.type = InputEvent::Type::Move;
  for (size_t i = 1; i < pts.size(); ++i) {
    e.pos = pts[i];
    s.steps.push_back(input_step(e));
  }
  e.type = InputEvent::Type::Up;
  e.pos = pts.back();
  s.steps.push_back(input_step(e));
}

}  // namespace

ReplayScript parse_replay(std::string_view text) {
  if (text.size() > params::kMaxFileBytes) throw InputError("the file is larger than the limit of 64 MiB");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text.begin(), text.end());
  } catch (const nlohmann::json::exception& e) {
    std::string what = e.what();
    const auto pos = what.find("] ");
    throw InputError("malformed JSON: " + (pos == std::string::npos ? what : what.substr(pos + 2)));
  }
  if (!j.is_object()) throw InputError("the replay is not a JSON object");
  params::check_fields(j, {"plushie-replay", "window", "events"}, "$");
  auto ver = j.find("plushie-replay");
  if (ver == j.end() || !ver->is_number_integer() || ver->get<int64_t>() != 1)
    throw InputError("$.plushie-replay: missing or not 1 (the replay format version)");
  ReplayScript s;
  if (auto w = j.find("window"); w != j.end()) {
    const Eigen::Vector2d size = read_point(*w, "$.window");
    if (size.x() < 64 || size.y() < 64 || size.x() > 8192 || size.y() > 8192 || size.x() != std::floor(size.x()) ||
        size.y() != std::floor(size.y()))
      throw InputError("$.window: width and height must be whole pixels from 64 to 8192");
    s.width = static_cast<int>(size.x());
    s.height = static_cast<int>(size.y());
  }
  auto ev = j.find("events");
  if (ev == j.end() || !ev->is_array()) throw InputError("$.events: missing or not a list");
  if (ev->size() > kMaxSteps) throw InputError("$.events: more than 200000 events");
  for (size_t i = 0; i < ev->size(); ++i) {
    const auto& e = (*ev)[i];
    const std::string p = "$.events[" + std::to_string(i) + "]";
    if (!e.is_object()) throw InputError(p + ": not an object");
    if (e.contains("stroke")) {
      params::check_fields(e, {"stroke"}, p);
      add_drag(s, read_points(e["stroke"], p + ".stroke"), MouseButton::Left, 0);
    } else if (e.contains("drag")) {
      params::check_fields(e, {"drag", "button", "shift"}, p);
      MouseButton b = MouseButton::Right;
      if (auto it = e.find("button"); it != e.end()) {
        const std::string name = it->is_string() ? it->get<std::string>() : "";
        if (name == "left") b = MouseButton::Left;
        else if (name == "middle") b = MouseButton::Middle;
        else if (name != "right") throw InputError(p + ".button: not \"left\", \"right\" or \"middle\"");
      }
      add_drag(s, read_points(e["drag"], p + ".drag"), b, read_flag(e, "shift", p) ? kModShift : 0);
    } else if (e.contains("mouse")) {
      // One mouse event of its own, so that frames can pass between a drag's moves (a live pull).
      params::check_fields(e, {"mouse", "at", "button"}, p);
      InputEvent in;
      const std::string kind = e["mouse"].is_string() ? e["mouse"].get<std::string>() : "";
      if (kind == "down") in.type = InputEvent::Type::Down;
      else if (kind == "move") in.type = InputEvent::Type::Move;
      else if (kind == "up") in.type = InputEvent::Type::Up;
      else throw InputError(p + ".mouse: not \"down\", \"move\" or \"up\"");
      if (!e.contains("at")) throw InputError(p + ".at: missing (where the cursor is)");
      in.pos = read_point(e["at"], p + ".at");
      if (auto it = e.find("button"); it != e.end()) {
        const std::string name = it->is_string() ? it->get<std::string>() : "";
        if (name == "right") in.button = MouseButton::Right;
        else if (name == "middle") in.button = MouseButton::Middle;
        else if (name != "left") throw InputError(p + ".button: not \"left\", \"right\" or \"middle\"");
      }
      s.steps.push_back(input_step(in));
    } else if (e.contains("click")) {
      params::check_fields(e, {"click"}, p);
      add_drag(s, {read_point(e["click"], p + ".click")}, MouseButton::Left, 0);
    } else if (e.contains("scroll")) {
      params::check_fields(e, {"scroll", "at"}, p);
      InputEvent in;
      in.type = InputEvent::Type::Scroll;
      in.scroll = params::read_number(e, "scroll", p, -100.0, 100.0, 0.0);
      if (!e.contains("at")) throw InputError(p + ".at: missing (where the cursor is)");
      in.pos = read_point(e["at"], p + ".at");
      s.steps.push_back(input_step(in));
    } else if (e.contains("key")) {
      params::check_fields(e, {"key", "ctrl", "shift"}, p);
      InputEvent in;
      in.type = InputEvent::Type::Key;
      const std::string k = e["key"].is_string() ? e["key"].get<std::string>() : "";
      if (k == "Escape") in.key = kKeyEscape;
      else if (k == "F1") in.key = kKeyF1;
      else if (k.size() == 1 && std::isprint(static_cast<unsigned char>(k[0])))
        in.key = std::toupper(static_cast<unsigned char>(k[0]));
      else throw InputError(p + ".key: not one character, \"Escape\" or \"F1\"");
      in.mods = (read_flag(e, "ctrl", p) ? kModCtrl : 0) | (read_flag(e, "shift", p) ? kModShift : 0);
      s.steps.push_back(input_step(in));
    } else if (e.contains("wait")) {
      params::check_fields(e, {"wait"}, p);
      if (e["wait"] != "idle") throw InputError(p + ".wait: only \"idle\" is known");
      s.steps.push_back(step_of(ReplayStep::Kind::Wait));
    } else if (e.contains("frames")) {
      params::check_fields(e, {"frames"}, p);
      ReplayStep st = step_of(ReplayStep::Kind::Frames);
      st.frames = static_cast<int>(params::read_number(e, "frames", p, 0.0, 100000.0, 0.0));
      s.steps.push_back(st);
    } else if (e.contains("screenshot")) {
      params::check_fields(e, {"screenshot"}, p);
      if (!e["screenshot"].is_string() || e["screenshot"].get<std::string>().empty())
        throw InputError(p + ".screenshot: not a file name");
      ReplayStep st = step_of(ReplayStep::Kind::Screenshot);
      st.path = e["screenshot"].get<std::string>();
      s.steps.push_back(st);
    } else if (e.contains("texture")) {
      params::check_fields(e, {"texture", "piece"}, p);
      if (!e["texture"].is_string()) throw InputError(p + ".texture: not a file name");
      ReplayStep st = step_of(ReplayStep::Kind::Texture);
      st.path = e["texture"].get<std::string>();
      const double piece = params::read_number(e, "piece", p, 0.0, 10000.0, 0.0);
      if (piece != std::floor(piece)) throw InputError(p + ".piece: not a whole number (0 is the first piece)");
      st.piece = static_cast<int>(piece);
      s.steps.push_back(st);
    } else if (e.contains("dialog")) {
      params::check_fields(e, {"dialog", "folder"}, p);
      if (e["dialog"] != "open" && e["dialog"] != "save-as")
        throw InputError(p + ".dialog: " + e["dialog"].dump() + " is not a dialog (\"open\" or \"save-as\")");
      ReplayStep st = step_of(ReplayStep::Kind::Dialog);
      st.path = e["dialog"].get<std::string>();
      if (e.contains("folder")) {
        if (!e["folder"].is_string() || e["folder"].get<std::string>().empty()) throw InputError(p + ".folder: not a folder name");
        st.folder = e["folder"].get<std::string>();
      }
      s.steps.push_back(st);
    } else if (e.contains("press")) {
      params::check_fields(e, {"press"}, p);
      const auto& b = e["press"];
      if (!b.is_string() || b.get<std::string>().find('/') == std::string::npos || b.get<std::string>().size() > 200)
        throw InputError(p + ".press: not a button (\"WINDOW/LABEL\", such as \"toolbar/Save as\")");
      ReplayStep st = step_of(ReplayStep::Kind::Press);
      st.path = b.get<std::string>();
      s.steps.push_back(st);
    } else {
      throw InputError(p + ": not an event (stroke, drag, click, mouse, scroll, key, wait, frames, screenshot, texture, dialog or press)");
    }
    if (s.steps.size() > kMaxSteps) throw InputError(p + ": more than 200000 events in all");
  }
  return s;
}

ReplayScript load_replay(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string() + ": cannot read the file");
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buf;
  buf << in.rdbuf();
  try {
    return parse_replay(buf.str());
  } catch (const InputError& e) {
    throw InputError(path.filename().string() + ": " + e.what());
  }
}

void play_headless(const ReplayScript& script, Controller& controller, Session& session) {
  controller.view3d = layout_view3d(script.width, script.height);
  for (const auto& step : script.steps) {
    if (step.kind == ReplayStep::Kind::Input) controller.handle(step.event);
    else if (step.kind == ReplayStep::Kind::Wait) {
      for (const auto& line : session.wait_idle()) controller.set_status(line);
    } else if (step.kind == ReplayStep::Kind::Texture) {
      controller.set_texture(static_cast<size_t>(step.piece), step.path);
    }
    for (const auto& line : session.poll()) controller.set_status(line);
  }
}

}  // namespace plushie::designer
