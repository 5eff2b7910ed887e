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

bool segment_meets_box(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::AlignedBox2d& box) {
  // Liang-Barsky: clip the segment's parameter range against each slab.
  double t0 = 0, t1 = 1;
  const Eigen::Vector2d d = b - a;
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-15) {
      if (a[k] < box.min()[k] || a[k] > box.max()[k]) return false;
      continue;
    }
    double u0 = (box.min()[k] - a[k]) / d[k], u1 = (box.max()[k] - a[k]) / d[k];
    if (u0 > u1) std::swap(u0, u1);
    t0 = std::max(t0, u0);
    t1 = std::min(t1, u1);
    if (t0 > t1) return false;
  }
  return true;
}

bool loops_meet_box(const std::vector<Polyline2>& loops, const Eigen::AlignedBox2d& box) {
  for (const auto& loop : loops)
    for (size_t k = 0; k < loop.size(); ++k)
      if (segment_meets_box(loop[k], loop[(k + 1) % loop.size()], box)) return true;
  return false;
}

}  // namespace

// Defined below; the tile search needs the page mapping.
static std::vector<Page> tile_piece(const Piece& piece, int index, int rot, bool banded, const Layout& L,
                                    const PrintOptions& o);

Eigen::AlignedBox2d placed_box(const Piece& piece, const Placement& pl) {
  const Eigen::AlignedBox2d box = turned_box(piece, pl.rotation);
  return {pl.offset, pl.offset + box.sizes()};
}

PageMap::PageMap(const Piece& piece, const Placement& pl) : turn_(rotation(pl.rotation)), offset_(pl.offset) {
  const Eigen::AlignedBox2d box = turned_box(piece, pl.rotation);
  corner_ = {box.min().x(), box.max().y()};
}

Eigen::Vector2d PageMap::operator()(const Eigen::Vector2d& uv) const {
  const Eigen::Vector2d r = turn_ * uv;
  return {r.x() - corner_.x() + offset_.x(), corner_.y() - r.y() + offset_.y()};
}

Eigen::Vector2d to_page(const Piece& piece, const Placement& pl, const Eigen::Vector2d& uv) { return PageMap(piece, pl)(uv); }

Layout layout_pieces(const std::vector<Piece>& pieces, const PrintOptions& o) {
  Layout L;
  L.format = page_format(o.page);
  const double W = L.format.width, H = L.format.height, m = o.margin;
  L.printable = {Eigen::Vector2d(m, m), Eigen::Vector2d(W - m, H - m)};
  L.content = {Eigen::Vector2d(m, m + kHeader), Eigen::Vector2d(W - m, H - m)};
  L.text_area = {Eigen::Vector2d(m, m + kHeader), Eigen::Vector2d(W - m, H - m - kSquareBand)};
  L.test_square = {Eigen::Vector2d(m, H - m - kSquare), Eigen::Vector2d(m + kSquare, H - m)};

  // Packing works on boxes grown by the gap at their right and bottom, over the content grown the same way,
  // so that neighbours keep the gap and the last piece may still touch the content's edge.
  const Eigen::Vector2d g(o.gap, o.gap);
  const Eigen::AlignedBox2d pack_area(L.content.min(), L.content.max() + g);
  const Eigen::AlignedBox2d square_block(L.test_square.min() - Eigen::Vector2d(0, kSquareBand - kSquare),
                                         L.test_square.max() + g);
  std::vector<MaxRects> free;
  auto new_page = [&] {
    L.pages.emplace_back();
    L.pages.back().test_square = L.test_square;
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

  // Tiles: the piece's box is cut into windows, neighbours sharing the overlap. A window fills the whole
  // content when every tile has room for the test square (on empty paper or inside the piece); otherwise
  // the windows stop above the test square's band at the bottom of the page.
  for (int i : too_large) {
    std::optional<std::vector<Page>> best;
    for (bool banded : {false, true})
      for (int rot : {0, 90}) {
        std::vector<Page> tiles = tile_piece(pieces[i], i, rot, banded, L, o);
        if (!tiles.empty() && (!best || tiles.size() < best->size())) best = std::move(tiles);
      }
    if (!best || L.pages.size() + best->size() > static_cast<size_t>(kMaxPages)) {
      const Eigen::Vector2d size = pieces[i].cut_box().sizes();
      throw InputError("the pattern needs more than " + std::to_string(kMaxPages) + " pages at 1:1 (piece \"" +
                       pieces[i].name + "\" is " + std::to_string(std::lround(size.x())) + " x " +
                       std::to_string(std::lround(size.y())) + " cm); draw the toy smaller");
    }
    for (auto& page : *best) L.pages.push_back(std::move(page));
  }
  return L;
}

static std::vector<Page> tile_grid(const Piece& piece, int index, int rot, bool banded, const Layout& L,
                                   const Eigen::AlignedBox2d& window, double ov, int rows, int cols,
                                   const Eigen::Vector2d& shift);

// The tiles of one piece turned by `rot`, or nothing when some tile has no room for its test square.
static std::vector<Page> tile_piece(const Piece& piece, int index, int rot, bool banded, const Layout& L,
                                    const PrintOptions& o) {
  const Eigen::AlignedBox2d window = banded ? L.text_area : L.content;
  const Eigen::Vector2d tc = window.sizes();
  const double ov = std::min(o.tile_overlap, 0.25 * std::min(tc.x(), tc.y()));
  const Eigen::Vector2d s = turned_box(piece, rot).sizes();
  const int cols = s.x() <= tc.x() ? 1 : static_cast<int>(std::ceil((s.x() - ov) / (tc.x() - ov)));
  const int rows = s.y() <= tc.y() ? 1 : static_cast<int>(std::ceil((s.y() - ov) / (tc.y() - ov)));
  if (static_cast<double>(rows) * cols > kMaxPages) return {};
  // The grid covers more than the piece: try the piece at the start, the middle and the end of that slack
  // in each direction, for the placement that leaves every tile room for its square.
  const Eigen::Vector2d slack(cols * (tc.x() - ov) + ov - s.x(), rows * (tc.y() - ov) + ov - s.y());
  for (double fy : {0.0, 0.5, 1.0})
    for (double fx : {0.0, 0.5, 1.0}) {
      if ((fx > 0 && slack.x() <= 0) || (fy > 0 && slack.y() <= 0) || (banded && (fx > 0 || fy > 0))) continue;
      std::vector<Page> pages = tile_grid(piece, index, rot, banded, L, window, ov, rows, cols,
                                          Eigen::Vector2d(fx * std::max(0.0, slack.x()), fy * std::max(0.0, slack.y())));
      if (!pages.empty()) return pages;
    }
  return {};
}

static std::vector<Page> tile_grid(const Piece& piece, int index, int rot, bool banded, const Layout& L,
                                   const Eigen::AlignedBox2d& window, double ov, int rows, int cols,
                                   const Eigen::Vector2d& shift) {
  const Eigen::Vector2d tc = window.sizes();
  std::vector<Page> pages;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      Page page;
      Tile t{index, r, c, rows, cols, window, tc.x() - ov, tc.y() - ov};
      const Eigen::Vector2d origin = window.min() + shift - Eigen::Vector2d(c * t.step_x, r * t.step_y);
      const Placement pl{index, rot, origin, false, window};
      page.tile = t;
      page.items.push_back(pl);
      if (banded) {
        page.test_square = L.test_square;
      } else {
        // Room for the square: away from the strips shared with neighbours (their alignment marks), and
        // either clear of the cut line or inside the sewing line with some margin.
        std::vector<Polyline2> cut, sewing;
        const PageMap to(piece, pl);
        for (const auto& loop : piece.cut) {
          cut.emplace_back();
          for (const auto& q : loop) cut.back().push_back(to(q));
        }
        for (const auto& loop : piece.sewing) {
          sewing.emplace_back();
          for (const auto& q : loop) sewing.back().push_back(to(q));
        }
        Eigen::AlignedBox2d room = window;
        if (c > 0) room.min().x() += ov;
        if (c + 1 < cols) room.max().x() -= ov;
        if (r > 0) room.min().y() += ov;
        if (r + 1 < rows) room.max().y() -= ov;
        std::optional<Eigen::AlignedBox2d> found, inside_found;
        const double step = 0.5;
        for (double y = room.max().y() - kSquare; y >= room.min().y() - 1e-9 && !found && !inside_found; y -= step)
          for (double x = room.min().x(); x + kSquare <= room.max().x() + 1e-9 && !found && !inside_found; x += step) {
            const Eigen::AlignedBox2d sq(Eigen::Vector2d(x, y), Eigen::Vector2d(x + kSquare, y + kSquare));
            if (loops_meet_box(cut, sq)) continue;
            if (!point_in_polygon(sq.center(), cut[0])) {
              found = sq;  // on empty paper
            } else if (!inside_found) {
              const Eigen::AlignedBox2d grown(sq.min() - Eigen::Vector2d(0.5, 0.5), sq.max() + Eigen::Vector2d(0.5, 0.5));
              bool in_hole = false;
              for (size_t h = 1; h < sewing.size(); ++h) in_hole = in_hole || point_in_polygon(sq.center(), sewing[h]);
              if (!in_hole && !loops_meet_box(sewing, grown)) inside_found = sq;
            }
          }
        if (!found) found = inside_found;
        if (!found) return {};
        page.test_square = *found;
      }
      pages.push_back(std::move(page));
    }
  return pages;
}

}  // namespace plushie::print
