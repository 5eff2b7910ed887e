#pragma once
// The thumbnails of an open offer (a part's fat and thin suggestions, the paper's Figure 4): each
// alternative's newest shape, refined by its own surface worker, drawn off-screen into a framebuffer
// object with the 3D view's direction, framed on the document's model and the stroke, and shown as an
// image where designer::layout_thumbnails puts it (the controller turns a click there into a choice).
#include <array>
#include <memory>

#include "frontends/glfw/app.hpp"

namespace plushie::gui {

class Thumbnails {
 public:
  Thumbnails() = default;
  ~Thumbnails();
  Thumbnails(const Thumbnails&) = delete;
  Thumbnails& operator=(const Thumbnails&) = delete;

  // GL: renders every alternative whose shape changed into its framebuffer; nothing without an offer.
  // sync: waits for the newest shapes' surfaces (screenshots).
  void render(App& a, double fb_scale, bool sync);
  // ImGui: the images, their labels and state, the hovered one outlined.
  void overlay(App& a) const;

 private:
  struct Slot {
    unsigned fbo = 0, color = 0, depth = 0;
    int pixels = 0;                     // the framebuffer's side
    uint64_t requested = ~0ull;         // the live shape's serial last sent to the worker
    uint64_t drawn = ~0ull;             // the surface serial last drawn
    uint64_t request_serial = 0;        // the worker's serial of the last request (0: none)
    std::unique_ptr<SurfaceWorker> surfaces;
    std::unique_ptr<Renderer> renderer;
  };
  void release(Slot& s);
  std::array<Slot, 2> slots_;
  designer::Camera camera_;  // the thumbnails' framing, set when an offer opens
  bool framed_ = false;
};

}  // namespace plushie::gui
