#include "frontends/designer/session.hpp"

#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <sstream>
#include <thread>

#include "engine/core/error.hpp"
#include "engine/core/parallel.hpp"
#include "ops/pattern_pull/pattern_pull.hpp"
#include "ops/pull/pull.hpp"

namespace plushie::designer {

Session::Session(Document& doc, const OperationRegistry& registry, RunOptions options)
    : doc_(doc), registry_(registry), options_(std::move(options)) {
  thread_ = std::thread([this] { worker(); });
}

Session::~Session() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
    queue_.clear();
    if (drag_) drag_->superseded = true;
  }
  cancel_ = true;
  cv_.notify_all();
  drag_cv_.notify_all();
  thread_.join();
}

void Session::submit(nlohmann::json op, bool quiet) {
  std::lock_guard lock(mu_);
  take_base_locked();
  queue_.push_back({{std::move(op)}, nullptr, nullptr, generation_, quiet});
  cv_.notify_all();
}

void Session::offer(std::vector<nlohmann::json> alternatives) {
  if (alternatives.empty()) return;
  std::lock_guard lock(mu_);
  take_base_locked();
  auto o = std::make_shared<Offer>();
  o->generation = generation_;
  o->ops = alternatives;
  o->shapes.resize(alternatives.size());
  o->cancel = std::make_unique<std::atomic<bool>[]>(alternatives.size());
  o->results.resize(alternatives.size());
  offer_ = o;
  queue_.push_back({std::move(alternatives), std::move(o), nullptr, generation_});
  cv_.notify_all();
}

void Session::drag_start(const Eigen::Vector2d& grab, const View& view) {
  auto d = std::make_shared<Drag>();
  d->grab = grab;
  d->view = view;
  start_drag(std::move(d));
}

void Session::drag_start_pattern(int32_t patch, const Eigen::Vector2d& grab) {
  auto d = std::make_shared<Drag>();
  d->grab = grab;
  d->patch = patch;
  start_drag(std::move(d));
}

void Session::start_drag(std::shared_ptr<Drag> d) {
  std::lock_guard lock(mu_);
  take_base_locked();
  drag_ = d;
  queue_.push_back({{}, nullptr, std::move(d), generation_});
  cv_.notify_all();
}

void Session::drag_to(const Eigen::Vector2d& cursor) {
  std::lock_guard lock(mu_);
  if (!drag_) return;
  drag_->cursor = cursor;
  drag_->superseded = true;
  drag_cv_.notify_all();
}

void Session::drag_end() {
  std::lock_guard lock(mu_);
  if (!drag_) return;
  drag_->ended = true;
  drag_->superseded = true;  // the last preview is not needed: the op itself runs next
  drag_.reset();
  drag_cv_.notify_all();
}

void Session::follow_drag(Drag& drag, const Model& start) {
  std::optional<ops::PullDrag> pull;
  Model last;  // a 2D drag's last state: the start pattern, the last shape reached
  try {
    if (drag.patch < 0) pull.emplace(start, drag.grab, drag.view);
    else last = start;
  } catch (const std::exception& e) {
    std::lock_guard lock(mu_);
    Result why;
    why.message = e.what();
    why.generation = generation_;
    results_.push_back(std::move(why));
    return;
  }
  for (;;) {
    Eigen::Vector2d cursor;
    {
      std::unique_lock lock(mu_);
      drag_cv_.wait(lock, [&] { return drag.ended || drag.cursor || stop_ || cancel_; });
      if (drag.ended || stop_ || cancel_ || !drag.cursor) return;
      cursor = *drag.cursor;
      drag.cursor.reset();
      drag.superseded = false;
    }
    RunOptions opt = options_;
    opt.cancel = &drag.superseded;
    opt.on_shape = [&](const Model& m, const RunProgress& p) { publish_live(shape_of(m, p, pull ? "pull" : "pattern-pull")); };
    try {
      if (pull) {
        pull->to(cursor, opt);
      } else {
        // Each cursor from the start pattern, warm from the last shape (as the 3D pull's PullDrag).
        Model work = last;
        work.pattern = start.pattern;
        ops::PatternPullOperation op(drag.patch, drag.grab, {cursor});
        run_operation(work, op, opt);
        last = std::move(work);
      }
    } catch (const Cancelled&) {
      // superseded by a newer cursor (or the drag ended): the last state stays the warm start
    } catch (const std::exception&) {
      // a cursor beyond reach (farther than the model's size): the model stays where it was
    }
  }
}

void Session::take_base_locked() {
  const bool fresh = (!running_ && queue_.empty() && results_.empty()) || base_generation_ != generation_;
  if (fresh) {
    base_ = doc_.model();  // copied on the UI thread, the only one that changes the document
    base_ops_ = doc_.state().design.ops.size();
    base_generation_ = generation_;
  }
}

bool Session::offering() const {
  std::lock_guard lock(mu_);
  return offer_ != nullptr;
}

std::vector<CandidateView> Session::candidates() const {
  std::lock_guard lock(mu_);
  std::vector<CandidateView> out;
  if (!offer_) return out;
  for (size_t i = 0; i < offer_->ops.size(); ++i) {
    CandidateView c;
    const auto& op = offer_->ops[i];
    c.label = op.contains("kind") && op["kind"].is_string() ? op["kind"].get<std::string>() : op_name(op);
    c.op = op;
    c.shape = offer_->shapes[i];
    if (const auto& r = offer_->results[i]) {
      c.finished = true;
      c.usable = r->model.has_value();
      c.message = r->message;
    }
    out.push_back(std::move(c));
  }
  return out;
}

bool Session::choose(size_t i) {
  std::lock_guard lock(mu_);
  if (!offer_ || i >= offer_->ops.size() || offer_->chosen) return false;
  if (offer_->results[i] && !offer_->results[i]->model) return false;
  offer_->chosen = i;
  for (size_t j = 0; j < offer_->ops.size(); ++j)
    if (j != i) offer_->cancel[j] = true;
  const bool all_ended = std::all_of(offer_->results.begin(), offer_->results.end(), [](const auto& r) { return r.has_value(); });
  if (all_ended) commit_choice_locked();
  return true;
}

void Session::commit_choice_locked() {
  Result& r = *offer_->results[*offer_->chosen];
  if (r.model && r.generation == base_generation_) {
    base_ = *r.model;
    ++base_ops_;
  }
  results_.push_back(std::move(r));
  offer_.reset();
}

void Session::cancel_all() {
  std::lock_guard lock(mu_);
  queue_.clear();
  ++generation_;
  if (running_) cancel_ = true;
  if (drag_) {
    drag_->ended = true;
    drag_->superseded = true;
    drag_.reset();
  }
  drag_cv_.notify_all();
  if (offer_) {
    for (size_t j = 0; j < offer_->ops.size(); ++j) offer_->cancel[j] = true;
    offer_.reset();
  }
}

bool Session::busy() const {
  std::lock_guard lock(mu_);
  return running_ || !queue_.empty() || !results_.empty();
}

bool Session::working() const {
  std::lock_guard lock(mu_);
  return running_ || !queue_.empty();
}

std::shared_ptr<const LiveShape> Session::live() const {
  std::lock_guard lock(mu_);
  return live_;
}

std::vector<std::string> Session::poll() {
  std::deque<Result> done;
  uint64_t generation = 0;
  {
    std::lock_guard lock(mu_);
    done.swap(results_);
    generation = generation_;
  }
  std::vector<std::string> lines;
  for (auto& r : done) {
    if (r.generation != generation) continue;  // cancelled, even if it finished before it noticed
    if (r.model) doc_.commit(std::move(r.op), std::move(*r.model), r.report);
    lines.push_back(std::move(r.message));
  }
  return lines;
}

std::vector<std::string> Session::wait_idle() {
  {
    std::unique_lock lock(mu_);
    idle_cv_.wait(lock, [&] { return !running_ && queue_.empty(); });
  }
  return poll();
}

std::shared_ptr<LiveShape> Session::shape_of(const Model& m, const RunProgress& p, std::string op) {
  auto shape = std::make_shared<LiveShape>();
  shape->mesh = m.mesh;
  shape->origin = m.origin;
  shape->progress = p;
  shape->op = std::move(op);
  return shape;
}

void Session::publish_live(std::shared_ptr<LiveShape> shape) {
  std::lock_guard lock(mu_);
  shape->serial = ++serial_;
  live_ = std::move(shape);
}

std::string Session::op_name(const nlohmann::json& op) {
  return op.is_object() && op.contains("op") && op["op"].is_string() ? op["op"].get<std::string>() : "?";
}

Session::Result Session::run_one(Model& model, const nlohmann::json& op, size_t index, std::atomic<bool>* cancel,
                                 const std::function<void(std::shared_ptr<LiveShape>)>& publish) {
  RunOptions opt = options_;
  opt.cancel = cancel;
  std::string name = op_name(op);
  if (op.is_object() && op.contains("kind") && op["kind"].is_string()) name += " (" + op["kind"].get<std::string>() + ")";
  opt.on_shape = [&](const Model& m, const RunProgress& p) { publish(shape_of(m, p, name)); };
  Result res;
  res.op = op;
  try {
    res.report = run_design_op(model, op, index, registry_, opt);
    std::ostringstream line;
    line << name << ": " << (res.report.converged ? "converged" : "did not converge") << " after "
         << res.report.iterations << " fit iterations, " << static_cast<long>(res.report.wall_ms) << " ms";
    if (!res.report.note.empty()) line << "; " << res.report.note;
    res.message = line.str();
    res.model = std::move(model);
  } catch (const Cancelled&) {
    res.message = name + ": cancelled";
  } catch (const std::exception& e) {
    res.message = e.what();
  }
  return res;
}

void Session::worker() {
  for (;;) {
    Job job;
    Model model;
    size_t index = 0;
    {
      std::unique_lock lock(mu_);
      cv_.wait(lock, [&] { return stop_ || !queue_.empty(); });
      if (stop_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
      running_ = true;
      cancel_ = false;
      model = *base_;
      index = base_ops_;
    }
    // One core stays with the window: the solver's arena is one thread short of the machine (the
    // result does not depend on the thread count).
    const int threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1);
    tbb::task_arena arena(threads);
    if (const std::shared_ptr<Drag> drag = job.drag) {
      arena.execute([&] { follow_drag(*drag, model); });
      std::lock_guard lock(mu_);
      // The last shape stays until the pull op that follows (quiet) is committed; nothing follows a cancel.
      if (queue_.empty() || !queue_.front().quiet) live_.reset();
      running_ = false;
      idle_cv_.notify_all();
      continue;
    }
    if (const std::shared_ptr<Offer> offer = job.offer) {
      // Every alternative at once, each on its own copy of the model (par::beside halves the list).
      std::function<void(size_t, size_t)> run_range = [&](size_t lo, size_t hi) {
        if (hi - lo == 1) {
          Model copy = model;
          Result r = run_one(copy, job.ops[lo], index, &offer->cancel[lo], [&, lo](std::shared_ptr<LiveShape> s) {
            std::lock_guard lock(mu_);
            s->serial = ++serial_;
            offer->shapes[lo] = std::move(s);
          });
          r.generation = job.generation;
          std::lock_guard lock(mu_);
          offer->results[lo] = std::move(r);
          return;
        }
        const size_t mid = lo + (hi - lo) / 2;
        par::beside([&] { run_range(lo, mid); }, [&] { run_range(mid, hi); });
      };
      arena.execute([&] { run_range(0, job.ops.size()); });
      std::lock_guard lock(mu_);
      // Chosen while it ran: committed now. None can be made: the offer closes with why (the same reason
      // once). Otherwise the offer waits for choose() or cancel_all().
      const bool none = std::none_of(offer->results.begin(), offer->results.end(), [](const auto& r) { return r->model.has_value(); });
      if (offer_ == offer && offer->chosen) {
        commit_choice_locked();
      } else if (offer_ == offer && none) {
        Result why;
        why.generation = job.generation;
        for (const auto& r : offer->results)
          if (why.message.find(r->message) == std::string::npos) why.message += (why.message.empty() ? "" : "; ") + r->message;
        results_.push_back(std::move(why));
        offer_.reset();
      }
      running_ = false;
      idle_cv_.notify_all();
      continue;
    }
    Result res;
    arena.execute([&] {
      res = run_one(model, job.ops.front(), index, &cancel_, [&](std::shared_ptr<LiveShape> s) {
        if (!job.quiet) publish_live(std::move(s));
      });
    });
    res.generation = job.generation;
    std::lock_guard lock(mu_);
    live_.reset();
    if (res.model) {
      if (job.generation == base_generation_) {
        base_ = *res.model;
        ++base_ops_;
      }
    } else {
      // What was queued behind it was drawn on the model this op would have made.
      // base_ still holds the last good model, which the next submission starts from.
      std::erase_if(queue_, [&](const Job& j) { return j.generation == job.generation; });
    }
    results_.push_back(std::move(res));
    running_ = false;
    idle_cv_.notify_all();
  }
}

}  // namespace plushie::designer
