// The toolbar, the status line and the dialogs: opening (unsaved changes are not dropped without
// asking), saving (an existing file is not replaced without asking), exporting, the recovery offer.
#include "frontends/glfw/panels.hpp"

#include <algorithm>
#include <cstdio>

#include "engine/io/export.hpp"

namespace plushie::gui {

using namespace designer;

// Opens a design file in place of the document (the running operation cancelled first); a file that
// cannot be opened leaves the document as it was and says why.
static void open_now(App& a, const std::filesystem::path& path) {
  try {
    a.session.cancel_all();
    a.session.poll();
    a.doc.replace(open_design(path, a.registry, {}));
    a.doc.path = path;
    a.save_box = path.string();
    a.framed = false;
    a.ctl.set_status("Opened " + path.string() + ".");
  } catch (const std::exception& e) {
    a.ctl.set_status(e.what());
  }
}

// Unsaved changes are not dropped without asking (draw_dialogs asks).
static void open_file(App& a, const std::filesystem::path& path) {
  if (a.doc.dirty && !a.doc.empty()) a.pending_open = path;
  else open_now(a, path);
}

static void save_file(App& a, const std::filesystem::path& path) {
  if (a.ctl.save(path)) a.save_box = path.string();
}

void start_browse(App& a, App::Browse mode) {
  std::error_code ec;
  const std::filesystem::path current = std::filesystem::absolute(a.save_box.empty() ? "design.json" : a.save_box, ec);
  if (ec || !a.browser.open(current.parent_path())) a.browser.open(std::filesystem::current_path(ec));
  a.browse_name = mode == App::Browse::SaveAs ? current.filename().string() : std::string();
  a.browse = mode;
  a.browse_started = false;
}

// The Open / Save As dialog and the two questions that may follow it.
void draw_dialogs(App& a) {
  if (a.browse != App::Browse::None) {
    const bool opening = a.browse == App::Browse::Open;
    const char* title = opening ? "Open a design" : "Save the design as";
    if (!a.browse_started) {
      ImGui::OpenPopup(title);
      a.browse_started = true;
    }
    ImGui::SetNextWindowSize(ImVec2(520, 420), ImGuiCond_Appearing);
    if (ImGui::BeginPopupModal(title, nullptr)) {
      ImGui::TextUnformatted(a.browser.folder().string().c_str());
      if (button(a, title, "Up")) a.browser.up();
      ImGui::SameLine();
      if (button(a, title, "Refresh")) a.browser.refresh();
      ImGui::BeginChild("entries", ImVec2(0, -3.0f * ImGui::GetFrameHeightWithSpacing()), true);
      std::string picked;  // applied after the loop: entering a folder replaces the listing
      for (const auto& e : a.browser.entries()) {
        const std::string label = e.folder ? e.name + "/" : e.name;
        if (ImGui::Selectable(label.c_str(), !e.folder && e.name == a.browse_name, ImGuiSelectableFlags_AllowDoubleClick)) {
          if (!e.folder) a.browse_name = e.name;
          if (e.folder || ImGui::IsMouseDoubleClicked(ImGuiMouseButton_Left)) picked = e.name;
        }
      }
      ImGui::EndChild();
      char name[512];
      std::snprintf(name, sizeof name, "%s", a.browse_name.c_str());
      ImGui::SetNextItemWidth(-1.0f);
      if (ImGui::InputTextWithHint("##name", "design.json", name, sizeof name)) a.browse_name = name;
      if (!a.browser.error().empty()) ImGui::TextColored(ImVec4(0.75f, 0.15f, 0.1f, 1.0f), "%s", a.browser.error().c_str());
      if (button(a, title, opening ? "Open" : "Save")) picked = a.browse_name;
      ImGui::SameLine();
      bool done = button(a, title, "Cancel") || ImGui::IsKeyPressed(ImGuiKey_Escape);
      if (!picked.empty() && a.browser.pick(picked)) {
        std::filesystem::path path = a.browser.chosen();
        if (opening) {
          open_file(a, path);
        } else {
          if (!path.has_extension()) path += ".json";
          std::error_code ec;
          if (std::filesystem::exists(path, ec)) a.pending_save = path;
          else save_file(a, path);
        }
        done = true;
      }
      if (done) {
        a.browse = App::Browse::None;
        ImGui::CloseCurrentPopup();
      }
      ImGui::EndPopup();
    } else {
      a.browse = App::Browse::None;
    }
  }
  // A question about a pending file: `yes` runs it, `no` drops it; either way it is answered.
  auto ask = [&a](std::filesystem::path& pending, const char* title, const std::string& text, const char* yes,
                  const char* no, auto&& on_yes) {
    if (pending.empty()) return;
    ImGui::OpenPopup(title);
    if (!ImGui::BeginPopupModal(title, nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
    ImGui::TextUnformatted(text.c_str());
    if (button(a, title, yes)) {
      const auto path = pending;
      pending.clear();
      on_yes(path);
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (button(a, title, no)) {
      pending.clear();
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  };
  ask(a.pending_open, "Unsaved changes",
      "The design has changes that are not saved.\nOpen " + a.pending_open.filename().string() + " and drop them?",
      "Open it", "Keep editing", [&](const std::filesystem::path& p) { open_now(a, p); });
  ask(a.pending_save, "Replace the file?", a.pending_save.string() + " already exists. Replace it?", "Replace", "Cancel",
      [&](const std::filesystem::path& p) { save_file(a, p); });
}

void draw_toolbar(App& a, int width) {
  ImGui::SetNextWindowPos(ImVec2(0, 0));
  ImGui::SetNextWindowSize(ImVec2(float(width), float(kToolbarHeight)));
  ImGui::Begin("toolbar", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
  const bool busy = a.session.busy();
  ImGui::BeginDisabled(!a.doc.can_undo() && !busy);
  if (button(a, "toolbar", "Undo")) a.ctl.undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(!a.doc.can_redo());
  if (button(a, "toolbar", "Redo")) a.ctl.redo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110);
  char buf[512];
  std::snprintf(buf, sizeof buf, "%s", a.save_box.c_str());
  if (ImGui::InputText("##file", buf, sizeof buf)) a.save_box = buf;
  ImGui::SameLine();
  if (button(a, "toolbar", "Save")) a.ctl.save(a.save_box);
  ImGui::SameLine();
  if (button(a, "toolbar", "Save as")) start_browse(a, App::Browse::SaveAs);
  ImGui::SameLine();
  if (button(a, "toolbar", "Open")) start_browse(a, App::Browse::Open);
  ImGui::SameLine();
  ImGui::BeginDisabled(a.doc.empty());
  if (button(a, "toolbar", "Export")) {
    try {
      const std::filesystem::path dir = std::filesystem::path(a.save_box).replace_extension("");
      std::filesystem::create_directories(dir);
      const auto job = print::make_print_job(a.doc.model(), print::PrintOptions{}, dir.filename().string());
      write_outputs(dir, a.doc.model(), a.doc.state().reports, print::printable_files(job));
      a.ctl.set_status("Exported model.obj, pattern.json and pattern.pdf to " + dir.string() + "/.");
    } catch (const std::exception& e) {
      a.ctl.set_status(e.what());
    }
  }
  ImGui::EndDisabled();
  // Gestures: the ones whose operation has not landed are shown disabled.
  for (GestureKind k : {GestureKind::Cut, GestureKind::Part, GestureKind::Pull}) {
    ImGui::SameLine();
    ImGui::BeginDisabled(!gesture_available(k, a.registry));
    ImGui::SmallButton(gesture_name(k));
    ImGui::EndDisabled();
  }
  ImGui::SameLine();
  ImGui::BeginDisabled(true);
  ImGui::SmallButton("seam mode");
  ImGui::SameLine();
  ImGui::SmallButton("erase mode");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(86);
  char tbuf[512];
  std::snprintf(tbuf, sizeof tbuf, "%s", a.texture_box.c_str());
  if (ImGui::InputTextWithHint("##texture", "image.png", tbuf, sizeof tbuf)) a.texture_box = tbuf;
  ImGui::SameLine();
  ImGui::BeginDisabled(a.selected_piece < 0 || a.texture_box.empty());
  if (button(a, "toolbar", "Texture")) {
    // read it again: it may have changed
    if (auto it = a.textures.find(designer::image_path(a.texture_box)); it != a.textures.end()) {
      a.renderer.delete_texture(it->second);
      a.textures.erase(it);
    }
    a.ctl.set_texture(static_cast<size_t>(a.selected_piece), a.texture_box);
  }
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled(a.selected_piece < 0);
  if (button(a, "toolbar", "Colour")) a.ctl.set_texture(static_cast<size_t>(a.selected_piece), "");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90);
  ImGui::SliderInt("smooth", &a.ctl.subdivision, 0, 3);
  ImGui::SameLine();
  ImGui::Checkbox("connectors", &a.ctl.connectors);
  ImGui::SameLine();
  ImGui::BeginDisabled(a.doc.empty());
  ImGui::Checkbox("pages", &a.ctl.show_pages);
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (button(a, "toolbar", "?")) a.ctl.show_help = !a.ctl.show_help;
  ImGui::End();
}

void draw_status(App& a, int width, int height) {
  ImGui::SetNextWindowPos(ImVec2(0, float(height - kStatusHeight)));
  ImGui::SetNextWindowSize(ImVec2(float(width), float(kStatusHeight)));
  ImGui::Begin("status", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove);
  if (auto live = a.session.live()) {
    ImGui::Text("%s: %s, fit iteration %d, %lld cycles, fit error %.3f cm    (Esc cancels)", live->op.c_str(),
                live->progress.at_equilibrium ? "fitting" : "inflating", live->progress.fit_iterations,
                static_cast<long long>(live->progress.cycles), live->progress.error_mean);
  } else if (const auto offered = a.session.candidates(); !offered.empty()) {
    // Those refused get no thumbnail: the line says why.
    int ready = 0;
    std::string refused;
    for (const auto& c : offered) {
      ready += c.finished && c.usable;
      if (c.finished && !c.usable) refused += "    " + c.label + ": " + c.message;
    }
    ImGui::Text("part: %d of %zu suggestions ready; click the one to keep, Esc for neither%s    %s", ready,
                designer::shown_candidates(offered).size(), refused.c_str(), a.ctl.status().c_str());
  } else {
    const Model& m = a.doc.model();
    ImGui::Text("%s    %d vertices, %zu pieces", a.ctl.status().c_str(), m.mesh.num_vertices(), m.pattern.patches.size());
  }
  ImGui::End();
}

void draw_recovery(App& a) {
  if (a.offer_recovery) {
    ImGui::OpenPopup("Recover");
    if (ImGui::BeginPopupModal("Recover", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
      ImGui::Text("The last session ended with unsaved work. Restore that design?");
      if (button(a, "Recover", "Restore")) {
        try {
          a.doc.replace(open_design(a.recovery, a.registry, {}));
          a.doc.dirty = true;
          a.framed = false;
          a.ctl.set_status("Restored the design from the last session.");
        } catch (const std::exception& e) {
          a.ctl.set_status(std::string("could not restore: ") + e.what());
        }
        a.offer_recovery = false;
        ImGui::CloseCurrentPopup();
      }
      ImGui::SameLine();
      if (button(a, "Recover", "Discard")) {
        clear_recovery(a.recovery);
        a.offer_recovery = false;
        ImGui::CloseCurrentPopup();
      }
      ImGui::EndPopup();
    }
  }
}

}  // namespace plushie::gui
