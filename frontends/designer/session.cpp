#include "frontends/designer/session.hpp"

#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <sstream>
#include <thread>

#include "engine/core/error.hpp"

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
  }
  cancel_ = true;
  cv_.notify_all();
  thread_.join();
}

void Session::submit(nlohmann::json op) {
  std::lock_guard lock(mu_);
  const bool fresh = (!running_ && queue_.empty() && results_.empty()) || base_generation_ != generation_;
  if (fresh) {
    base_ = doc_.model();  // copied on the UI thread, the only one that changes the document
    base_ops_ = doc_.state().design.ops.size();
    base_generation_ = generation_;
  }
  queue_.push_back({std::move(op), generation_});
  cv_.notify_all();
}

void Session::cancel_all() {
  std::lock_guard lock(mu_);
  queue_.clear();
  ++generation_;
  if (running_) cancel_ = true;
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
    RunOptions opt = options_;
    opt.cancel = &cancel_;
    const std::string name =
        job.op.is_object() && job.op.contains("op") && job.op["op"].is_string() ? job.op["op"].get<std::string>() : "?";
    opt.on_shape = [&](const Model& m, const RunProgress& p) {
      auto shape = std::make_shared<LiveShape>();
      shape->mesh = m.mesh;
      shape->origin = m.origin;
      shape->progress = p;
      shape->op = name;
      std::lock_guard lock(mu_);
      shape->serial = ++serial_;
      live_ = std::move(shape);
    };
    Result res;
    res.op = job.op;
    res.generation = job.generation;
    try {
      // One core stays with the window: the solver's arena is one thread short of the machine (the
      // result does not depend on the thread count).
      const int threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()) - 1);
      tbb::task_arena arena(threads);
      arena.execute([&] { res.report = run_design_op(model, job.op, index, registry_, opt); });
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
