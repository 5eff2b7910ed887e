#pragma once
// Recorded sessions: a JSON list of mouse and key events that the designer plays exactly as if they came
// from the window (`plushie-gui --replay EVENTS.json --screenshot OUT.png`), and that tests play without
// any window. docs/ops/designer.md describes the format:
//
//   {"plushie-replay": 1, "window": [W, H], "events": [
//      {"stroke": [[x, y], ...]},                       left-button stroke, window pixels
//      {"drag": [[x, y], ...], "button": "right", "shift": false},
//      {"click": [x, y]},                               a left-button press and release (a thumbnail)
//      {"mouse": "down", "at": [x, y], "button": "left"},  one press, move or release ("down", "move",
//                                                       "up"), so frames can pass within a drag
//      {"scroll": 2, "at": [x, y]},
//      {"key": "Z", "ctrl": true, "shift": true},       one character, "Escape" or "F1"
//      {"wait": "idle"},                                until the running operations are done
//      {"frames": 30},                                  draw this many frames (the window only)
//      {"screenshot": "file.png"},                      save the current frame (the window only)
//      {"texture": "image.png", "piece": 0},            a texture image on a piece ("" removes it)
//      {"dialog": "open", "folder": "dir"},             show the Open ("open") or Save As ("save-as")
//                                                       dialog, listing `folder` (optional; the window only)
//      {"press": "toolbar/Save as"} ]}                  click a button of the window's UI: its window's
//                                                       title (or "toolbar"), a slash, its label (the
//                                                       window only; a button not on the screen fails)
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "frontends/designer/controller.hpp"

namespace plushie::designer {

struct ReplayStep {
  enum class Kind { Input, Wait, Frames, Screenshot, Texture, Dialog, Press } kind = Kind::Input;
  InputEvent event;
  int frames = 0;      // Frames
  int piece = 0;       // Texture: the piece's index
  std::string path;    // Screenshot, Texture; Dialog: "open" or "save-as"; Press: "window/label"
  std::string folder;  // Dialog: the folder to list (empty: the file name box's)
};

struct ReplayScript {
  int width = 1280, height = 720;
  std::vector<ReplayStep> steps;
};

// Throws InputError with the JSON path of anything malformed.
ReplayScript parse_replay(std::string_view text);
ReplayScript load_replay(const std::filesystem::path& path);

// Plays the input and wait steps against a controller (frames and screenshots need a window; skipped).
void play_headless(const ReplayScript& script, Controller& controller, Session& session);

}  // namespace plushie::designer
