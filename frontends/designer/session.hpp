#pragma once
// Runs the document's operations on a worker thread so that the window never waits for the solver:
// gestures are queued (each runs on the result of the one before), the running one can be cancelled, and
// the shape of the running operation is published after every chunk of solver steps so the views can show
// the model inflating (the paper's test users preferred to watch it).
//
// A gesture with two readings (a part: fat or thin, the paper's Figure 4) is offered instead of submitted:
// every alternative runs at once, each on its own copy of the model with its own live shape, and none
// reaches the document until the UI thread chooses one (choose), or neither (cancel_all). An offer of
// which no alternative can be made closes by itself, its reasons the result poll() reports.
//
// Threads: submit/offer/choose/cancel/poll/live are called by the UI thread; the worker runs run_design_op (whose
// simulation is itself parallel through oneTBB) on a copy of the document's model. The document is only
// changed by poll(), on the UI thread, so drawing it never races with the solver.
#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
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

// One alternative of an offer as the thumbnails show it.
struct CandidateView {
  std::string label;                       // the alternative's "kind" (or its op name)
  nlohmann::json op;                       // the alternative as the design would record it
  std::shared_ptr<const LiveShape> shape;  // the newest shape: inflating, or its final one
  bool finished = false;                   // its run ended (succeeded or refused)
  bool usable = false;                     // finished with a model that can be chosen
  std::string message;                     // when finished: its report line, or why it was refused
};

class Session {
 public:
  Session(Document& doc, const OperationRegistry& registry, RunOptions options = {});
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  // Queued behind what is running. quiet: its shapes are not published (the live drag's last shape stays
  // on screen while the pull it ended with runs).
  void submit(nlohmann::json op, bool quiet = false);
  // Queues alternatives of one gesture, run at once when their turn comes; the results wait for choose.
  // Nothing may be submitted or offered while an offer is open (offering()).
  void offer(std::vector<nlohmann::json> alternatives);
  bool offering() const;  // an offer is queued, running or waiting for a choice
  std::vector<CandidateView> candidates() const;  // the open offer's alternatives (empty: none)
  // Takes alternative i: committed to the document by the next poll once it has finished (a choice made
  // while it runs cancels the others at once). False, with nothing changed, when i is out of range or
  // that alternative was refused.
  bool choose(size_t i);

  // A live 3D pull (docs/ops/pull.md): the model follows the cursor while the mouse moves. drag_start
  // queues it like an operation (grabbing a seam of the model the queue ends with); drag_to gives the
  // newest cursor (view-plane cm), which supersedes the one being solved; the live shape is published as
  // an operation's is. drag_end stops following: the caller then submits the pull op with the whole drag,
  // which runs from the drag's start like any op (what `plushie run` gives), so nothing of the live drag
  // reaches the document. A grab near no seam ends the drag with why (poll's line).
  void drag_start(const Eigen::Vector2d& grab, const View& view);
  // The same for a piece's edge dragged in the 2D pattern (docs/ops/pattern-pull.md): grab and cursors in
  // that piece's own (u, v); the caller ends it with a pattern-pull op.
  void drag_start_pattern(int32_t patch, const Eigen::Vector2d& grab);
  void drag_to(const Eigen::Vector2d& cursor);
  void drag_end();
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
  struct Offer;
  struct Drag {
    Eigen::Vector2d grab{0, 0};
    View view;
    int32_t patch = -1;                     // a 2D drag of this piece's edge; -1: a 3D pull
    std::optional<Eigen::Vector2d> cursor;  // the newest, not yet taken
    bool ended = false;
    std::atomic<bool> superseded{false};    // a newer cursor came while one was being solved
  };
  struct Job {
    std::vector<nlohmann::json> ops;  // one, or the alternatives of an offer
    std::shared_ptr<Offer> offer;  // set for an offer
    std::shared_ptr<Drag> drag;    // set for a live pull
    uint64_t generation = 0;
    bool quiet = false;
  };
  struct Result {
    nlohmann::json op;
    uint64_t generation = 0;
    std::optional<Model> model;
    OpReport report;
    std::string message;
  };
  // The open offer: per alternative its op, live shape, cancel flag and result; chosen once picked.
  struct Offer {
    uint64_t generation = 0;
    std::vector<nlohmann::json> ops;
    std::vector<std::shared_ptr<const LiveShape>> shapes;
    std::unique_ptr<std::atomic<bool>[]> cancel;  // one per alternative
    std::vector<std::optional<Result>> results;  // set when that alternative's run has ended
    std::optional<size_t> chosen;
  };
  void worker();
  void follow_drag(Drag& drag, const Model& start);
  void start_drag(std::shared_ptr<Drag> drag);  // queued like an operation
  Result run_one(Model& model, const nlohmann::json& op, size_t index, std::atomic<bool>* cancel,
                 const std::function<void(std::shared_ptr<LiveShape>)>& publish);
  void commit_choice_locked();
  void take_base_locked();  // the model the next job starts from, when nothing before it is pending
  static std::string op_name(const nlohmann::json& op);
  static std::shared_ptr<LiveShape> shape_of(const Model& m, const RunProgress& p, std::string op);
  void publish_live(std::shared_ptr<LiveShape> shape);  // the running op's (or drag's) newest shape  // moves the chosen, finished alternative to results_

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
  std::shared_ptr<Offer> offer_;  // the worker holds its own reference while it runs the offer
  std::shared_ptr<Drag> drag_;    // the live pull being followed (or queued)
  std::condition_variable drag_cv_;
  uint64_t serial_ = 0;
  std::thread thread_;
};

}  // namespace plushie::designer
