// Page layout: pieces packed onto pages (MaxRects over each page's free rectangles, turns of 90 degrees
// allowed), pieces placed by hand kept where they are, and pieces too large for a page tiled over several
// pages that overlap by a margin.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "engine/core/error.hpp"
#include "engine/print/print.hpp"

namespace plushie::print {

namespace {

constexpr double kHeader = 1.0;       // cm at the top of the printable area: title and page number
constexpr double kSquare = 10.0;      // the test square's side, cm
constexpr double kSquareBand = 10.6;  // the test square and the space above it

Eigen::Matrix2d rotation(int degrees) {
  Eigen::Matrix2d r;
  switch (((degrees % 360) + 360) % 360) {
    case 90: r << 0, -1, 1, 0; break;
    case 180: r << -1, 0, 0, -1; break;
    case 270: r << 0, 1, -1, 0; break;
    default: r << 1, 0, 0, 1; break;
  }
  return r;
}

Eigen::AlignedBox2d turned_box(const Piece& piece, int degrees) {
  const Eigen::Matrix2d r = rotation(degrees);
  Eigen::AlignedBox2d box;
  for (const auto& loop : piece.cut)
    for (const auto& p : loop) box.extend(Eigen::Vector2d(r * p));
  return box;
}

bool overlaps(const Eigen::AlignedBox2d& a, const Eigen::AlignedBox2d& b) {
  return a.min().x() < b.max().x() && b.min().x() < a.max().x() && a.min().y() < b.max().y() && b.min().y() < a.max().y();
}

// Free space of one page as maximal rectangles (Jylanki's MaxRects).
class MaxRects {
 public:
  explicit MaxRects(const Eigen::AlignedBox2d& area) { free_.push_back(area); }

  void occupy(const Eigen::AlignedBox2d& used) {
    std::vector<Eigen::AlignedBox2d> next;
    for (const auto& f : free_) {
      if (!overlaps(f, used)) {
        next.push_back(f);
        continue;
      }
      if (used.min().x() > f.min().x())
        next.emplace_back(f.min(), Eigen::Vector2d(used.min().x(), f.max().y()));
      if (used.max().x() < f.max().x())
        next.emplace_back(Eigen::Vector2d(used.max().x(), f.min().y()), f.max());
      if (used.min().y() > f.min().y())
        next.emplace_back(f.min(), Eigen::Vector2d(f.max().x(), used.min().y()));
      if (used.max().y() < f.max().y())
        next.emplace_back(Eigen::Vector2d(f.min().x(), used.max().y()), f.max());
    }
    // Drop rectangles inside others.
    free_.clear();
    for (size_t i = 0; i < next.size(); ++i) {
      bool contained = false;
      for (size_t j = 0; j < next.size() && !contained; ++j)
        if (i != j && next[j].contains(next[i]) && (!next[i].contains(next[j]) || j < i)) contained = true;
      if (!contained) free_.push_back(next[i]);
    }
  }

  // Best short side fit: the free rectangle that leaves the least room along its shorter leftover side.
  // Returns the top-left corner, or nothing.
  std::optional<std::pair<Eigen::Vector2d, double>> find(double w, double h) const {
    std::optional<std::pair<Eigen::Vector2d, double>> best;
    for (const auto& f : free_) {
      const Eigen::Vector2d size = f.sizes();
      if (size.x() + 1e-9 < w || size.y() + 1e-9 < h) continue;
      const double score = std::min(size.x() - w, size.y() - h) + 1e-6 * (f.min().y() + f.min().x());
      if (!best || score < best->second) best = {{f.min(), score}};
    }
    return best;
  }

 private:
  std::vector<Eigen::AlignedBox2d> free_;
};

}  // namespace

Eigen::AlignedBox2d placed_box(const Piece& piece, const Placement& pl) {
  const Eigen::AlignedBox2d box = turned_box(piece, pl.rotation);
  return {pl.offset, pl.offset + box.sizes()};
}

Eigen::Vector2d to_page(const Piece& piece, const Placement& pl, const Eigen::Vector2d& uv) {
  const Eigen::AlignedBox2d box = turned_box(piece, pl.rotation);
  const Eigen::Vector2d r = rotation(pl.rotation) * uv;
  return {r.x() - box.min().x() + pl.offset.x(), box.max().y() - r.y() + pl.offset.y()};
}

Layout layout_pieces(const std::vector<Piece>& pieces, const PrintOptions& o) {
  Layout L;
  L.format = page_format(o.page);
  const double W = L.format.width, H = L.format.height, m = o.margin;
  L.printable = {Eigen::Vector2d(m, m), Eigen::Vector2d(W - m, H - m)};
  L.content = {Eigen::Vector2d(m, m + kHeader), Eigen::Vector2d(W - m, H - m)};
  L.tile_content = {Eigen::Vector2d(m, m + kHeader), Eigen::Vector2d(W - m, H - m - kSquareBand)};
  L.test_square = {Eigen::Vector2d(m, H - m - kSquare), Eigen::Vector2d(m + kSquare, H - m)};
  L.map_box = {Eigen::Vector2d(m + kSquareBand, H - m - kSquare), Eigen::Vector2d(W - m, H - m)};

  // Packing works on boxes grown by the gap at their right and bottom, over the content grown the same way,
  // so that neighbours keep the gap and the last piece may still touch the content's edge.
  const Eigen::Vector2d g(o.gap, o.gap);
  const Eigen::AlignedBox2d pack_area(L.content.min(), L.content.max() + g);
  const Eigen::AlignedBox2d square_block(L.test_square.min() - Eigen::Vector2d(0, kSquareBand - kSquare),
                                         L.test_square.max() + g);
  std::vector<MaxRects> free;
  auto new_page = [&] {
    L.pages.emplace_back();
    free.emplace_back(pack_area);
    free.back().occupy(square_block);
  };

  std::vector<uint8_t> placed(pieces.size(), 0);
  std::vector<std::pair<int, Eigen::AlignedBox2d>> manual_boxes;  // page, box
  for (size_t k = 0; k < o.positions.size(); ++k) {
    const ManualPosition& mp = o.positions[k];
    const std::string where = "$.print.positions[" + std::to_string(k) + "]";
    int idx = -1;
    for (size_t i = 0; i < pieces.size(); ++i)
      if (pieces[i].patch_id == mp.patch) idx = static_cast<int>(i);
    if (idx < 0) throw InputError(where + ".patch: the pattern has no patch " + std::to_string(mp.patch));
    Placement pl{idx, mp.rotation, Eigen::Vector2d(mp.x, mp.y), true, std::nullopt};
    const Eigen::AlignedBox2d box = placed_box(pieces[idx], pl);
    if (!L.content.contains(box))
      throw InputError(where + ": patch " + std::to_string(mp.patch) + " (" + pieces[idx].name + ", " +
                       format_length(box.sizes().x(), Units::Cm) + " x " + format_length(box.sizes().y(), Units::Cm) +
                       " with its allowance) does not fit inside the page's printable area there");
    if (overlaps(box, L.test_square) || overlaps(box, square_block))
      throw InputError(where + ": patch " + std::to_string(mp.patch) + " covers the 10 cm test square");
    for (const auto& [page, other] : manual_boxes)
      if (page == mp.page && overlaps(box, other))
        throw InputError(where + ": patch " + std::to_string(mp.patch) + " overlaps another placed piece");
    while (static_cast<int>(L.pages.size()) <= mp.page) new_page();
    L.pages[mp.page].items.push_back(pl);
    free[mp.page].occupy({box.min(), box.max() + g});
    manual_boxes.emplace_back(mp.page, box);
    placed[idx] = 1;
  }

  // Larger pieces first.
  std::vector<int> order(pieces.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    return pieces[a].cut_box().volume() > pieces[b].cut_box().volume();
  });
  std::vector<int> too_large;
  for (int i : order) {
    if (placed[i]) continue;
    bool done = false;
    for (size_t p = 0; p <= L.pages.size() && !done; ++p) {
      if (p == L.pages.size()) {
        // A fresh page: if the piece does not fit even there, it is tiled.
        MaxRects empty(pack_area);
        empty.occupy(square_block);
        bool fits = false;
        for (int rot : {0, 90}) {
          const Eigen::Vector2d s = turned_box(pieces[i], rot).sizes() + g;
          fits = fits || empty.find(s.x(), s.y()).has_value();
        }
        if (!fits) break;
        new_page();
      }
      if (L.pages[p].tile) continue;
      std::optional<std::pair<Eigen::Vector2d, double>> best;
      int best_rot = 0;
      for (int rot : {0, 90}) {
        const Eigen::Vector2d s = turned_box(pieces[i], rot).sizes() + g;
        auto at = free[p].find(s.x(), s.y());
        if (at && (!best || at->second < best->second - 1e-9)) {
          best = at;
          best_rot = rot;
        }
      }
      if (!best) continue;
      Placement pl{i, best_rot, best->first, false, std::nullopt};
      const Eigen::AlignedBox2d box = placed_box(pieces[i], pl);
      free[p].occupy({box.min(), box.max() + g});
      L.pages[p].items.push_back(pl);
      done = true;
    }
    if (!done) too_large.push_back(i);
  }

  // Tiles: the piece's box is cut into windows of the tile content, neighbours sharing the overlap.
  const Eigen::Vector2d tc = L.tile_content.sizes();
  const double ov = std::min(o.tile_overlap, 0.25 * std::min(tc.x(), tc.y()));
  for (int i : too_large) {
    int best_rot = 0, best_rows = 0, best_cols = 0;
    for (int rot : {0, 90}) {
      const Eigen::Vector2d s = turned_box(pieces[i], rot).sizes();
      const int cols = s.x() <= tc.x() ? 1 : static_cast<int>(std::ceil((s.x() - ov) / (tc.x() - ov)));
      const int rows = s.y() <= tc.y() ? 1 : static_cast<int>(std::ceil((s.y() - ov) / (tc.y() - ov)));
      if (best_rows == 0 || rows * cols < best_rows * best_cols) {
        best_rot = rot;
        best_rows = rows;
        best_cols = cols;
      }
    }
    if (L.pages.size() + best_rows * best_cols > kMaxPages)
      throw InputError("the pattern needs more than " + std::to_string(int(kMaxPages)) + " pages");
    for (int r = 0; r < best_rows; ++r)
      for (int c = 0; c < best_cols; ++c) {
        Page page;
        Tile t{i, r, c, best_rows, best_cols, tc.x() - ov, tc.y() - ov};
        page.tile = t;
        const Eigen::Vector2d origin = L.tile_content.min() - Eigen::Vector2d(c * t.step_x, r * t.step_y);
        page.items.push_back({i, best_rot, origin, false, L.tile_content});
        L.pages.push_back(std::move(page));
      }
  }
  return L;
}

}  // namespace plushie::print
