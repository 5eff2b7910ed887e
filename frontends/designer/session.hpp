#pragma once
// Runs the document's operations on a worker thread so that the window never waits for the solver:
// gestures are queued (each runs on the result of the one before), the running one can be cancelled, and
// the shape of the running operation is published after every chunk of solver steps so the views can show
// the model inflating (the paper's test users preferred to watch it).
//
// Threads: submit/cancel/poll/live are called by the UI thread; the worker runs run_design_op (whose
// simulation is itself parallel through oneTBB) on a copy of the document's model. The document is only
// changed by poll(), on the UI thread, so drawing it never races with the solver.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "engine/op/operation.hpp"
#include "frontends/designer/document.hpp"

namespace plushie::designer {

// The intermediate shape of the running operation.
struct LiveShape {
  SimMesh mesh;            // topology and positions (relative to origin)
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  RunProgress progress;
  std::string op;          // the operation's name
  uint64_t serial = 0;     // increases with every publication
};

class Session {
 public:
  Session(Document& doc, const OperationRegistry& registry, RunOptions options = {});
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  void submit(nlohmann::json op);  // queued behind what is running
  // Cancels the running operation and drops the queue without waiting: the worker stops at its next
  // chunk, and nothing submitted before this call reaches the document.
  void cancel_all();
  bool busy() const;               // something running or queued, or a result not yet polled
  bool working() const;            // something running or queued (results may wait for poll)
  // UI thread: commits finished operations to the document; returns one line per finished or failed op.
  std::vector<std::string> poll();
  std::shared_ptr<const LiveShape> live() const;  // null when nothing is running
  // Blocks until nothing is running or queued, then polls (replays and tests).
  std::vector<std::string> wait_idle();

 private:
  struct Job {
    nlohmann::json op;
    uint64_t generation = 0;
  };
  struct Result {
    nlohmann::json op;
    uint64_t generation = 0;
    std::optional<Model> model;
    OpReport report;
    std::string message;
  };
  void worker();

  Document& doc_;
  const OperationRegistry& registry_;
  RunOptions options_;
  mutable std::mutex mu_;
  std::condition_variable cv_, idle_cv_;
  std::deque<Job> queue_;
  std::deque<Result> results_;
  std::optional<Model> base_;  // the model the next job starts from: the last result, or the document
  size_t base_ops_ = 0;        // how many ops the base model has
  uint64_t generation_ = 0;    // incremented by cancel_all
  uint64_t base_generation_ = ~0ull;
  bool running_ = false, stop_ = false;
  std::atomic<bool> cancel_{false};
  std::shared_ptr<const LiveShape> live_;
  uint64_t serial_ = 0;
  std::thread thread_;
};

}  // namespace plushie::designer
