// WorkCell: the LEGO-tower cell of the paper (one human, one robot arm, one pacing policy) on one
// Simulation. run_round() simulates one round (one tower) and returns its measures.
#pragma once

#include "sim/pacing_policy.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"
#include "sim/small_event_queue.hpp"

#include <array>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace hrcsim::sim {

/// One cycle (one cube A and its B cubes) of a round. Times are seconds from the round start.
struct CycleRecord {
  int cycle = 0;
  double ready_time = 0;    ///< the human was ready for this cycle's cube (previous cycle ended)
  double arrival_time = 0;  ///< the cube reached the handover point
  double handover_time = 0; ///< the human took it: max(ready, arrival)
  double end_time = 0;      ///< the cycle's last B cube was placed
  double human_wait_s = 0;  ///< handover - ready
  double robot_hold_s = 0;  ///< handover - arrival
  /// The policy's prediction of end_time when the robot set off with the next cube (NaN when
  /// the policy does not predict, or for the last cycle).
  double predicted_end = 0;
  /// Weights in force after the cycle's correction (policies that predict only).
  std::optional<AdaptiveWeights> weights;
};

/// The measures of one round. assembly_time = human_busy + human_idle = robot_busy + robot_idle.
struct RoundResult {
  double assembly_time = 0; ///< task start to the last B cube placed
  double human_idle = 0;    ///< waiting for cube A
  double robot_idle = 0;    ///< robot_hold + robot_wait
  double robot_hold = 0;    ///< at the handover point with a cube, human still busy
  double robot_wait = 0;    ///< free, with no chunk that fits before the next delivery
  double human_busy = 0;
  double robot_busy = 0;    ///< motions, handovers and secondary work (a chunk cut by the end counts)
  double total_idle() const { return human_idle + robot_idle; }
  /// Both agents active at once: the human taking, attaching or placing cubes while the robot
  /// delivers, hands over, returns or runs a secondary chunk.
  double concurrent_activity = 0;
  /// Sum over handovers of (cube arrival - human ready): positive when the human waited for the
  /// robot, negative when the cube waited for the human. Equals human_idle - robot_hold.
  double functional_delay = 0;
  int secondary_chunks = 0; ///< completed before the round ended
  std::uint64_t events = 0;
  std::vector<CycleRecord> cycles;
};

/// One entry of the event trace (`hrcsim run --trace-out`).
struct TraceEvent {
  double time;
  std::string_view actor; ///< "human" or "robot"
  std::string_view kind;
  int cycle; ///< 1-based: cycle k runs from the delivery of cube A number k to its last B cube
  int cube;  ///< B cube within the cycle (1-based), 0 for an event of no B cube (written NA)
};

/// Receives every trace event of a round, in time order. Optional: the work cell runs without.
class TraceSink {
public:
  virtual ~TraceSink() = default;
  /// Called by StudyRunner before each round it simulates.
  virtual void begin_round(int /*subject*/, int /*round*/, Model /*model*/) {}
  virtual void on_event(const TraceEvent& event) = 0;
};

/// The work cell on an event engine. `Engine` is Simulation in hrcsim; the benchmark also runs
/// the same model on a minimal reference heap to measure the engine alone. An Engine offers
/// now, schedule / schedule_at of member functions, cancel, run, stop, reset, reserve,
/// set_event_limit and events_run, as Simulation does.
template <class Engine> class BasicWorkCell {
public:
  /// Keeps a reference to `scenario`, which must outlive the cell; the values its events read
  /// at every step are copied now, as the policies copy theirs.
  explicit BasicWorkCell(const Scenario& scenario);

  /// Simulates one round. `cube_times` holds the B cube durations, cycle by cycle
  /// (cycles x cubes_per_cycle values, all > 0). The policy is reset first. The result is valid
  /// until the next call. Throws HorizonError when the round exceeds the scenario's limits.
  const RoundResult& run_round(PacingPolicy& policy, std::span<const double> cube_times,
                               TraceSink* trace = nullptr);

  /// The shortcuts (on by default) leave every result the same, bit for bit: picks the policy
  /// does not read are not scheduled (PacingPolicy::observes_pick) unless a trace needs them; a
  /// placement asks a policy that does not learn from it only when the robot is free
  /// (PacingPolicy::observes_placements); a chunk end the policy's last promise covers
  /// (Decision::chunks_until) starts the next chunk without asking; and, on an engine that
  /// allows it, the cell holds the chunk end and the next placement itself. Off, every pick is
  /// an event, every event asks and everything is listed: the reference the shortcuts are
  /// tested against (tests/sim/fast_path_test.cpp).
  void set_shortcuts(bool enabled) { shortcuts_ = enabled; }

private:
  enum Human { h_waiting, h_taking, h_attaching, h_cubes, h_done, human_states };
  enum Robot { r_delivering, r_holding, r_handover, r_returning, r_secondary, r_waiting,
               robot_states };

  /// Time spent in each state; entering a state closes the previous one.
  template <std::size_t N> struct Clock {
    int state = 0;
    double since = 0;
    std::array<double, N> total{};
    void enter(int next, double now) {
      total[state] += now - since;
      state = next;
      since = now;
    }
  };

  // State changes go through these, so the time both agents are active is accounted for.
  void enter_human(Human next, double now);
  void enter_robot(Robot next, double now);
  void account_concurrency(double now);
  void start_delivery();
  void begin_handover();
  [[gnu::always_inline]] inline void start_cube(int cube);
  [[noreturn, gnu::cold, gnu::noinline]] void past_horizon(double now) const;
  void start_chunk(double now);
  // Flattened: every handler it calls inlines into the loop (2.3 % fewer instructions).
  [[gnu::flatten]] void run_events();
  bool chunk_promised(double now) const {
    return shortcuts_ && now < chunks_until_ &&
           now + chunk_s_ <= chunks_until_;
  }
  void robot_becomes_free(Trigger trigger);
  void ask(Trigger trigger);
  void act(const Decision& decision);
  void finish();
  void trace(std::string_view actor, std::string_view kind, int cube = 0) {
    if (trace_) [[unlikely]]
      emit(actor, kind, cube);
  }
  void emit(std::string_view actor, std::string_view kind, int cube);

  void on_robot_arrived(std::uint64_t);
  void on_handover_done(std::uint64_t);
  void on_attach_done(std::uint64_t);
  void on_cube_picked(std::uint64_t cube);
  void on_cube_placed(std::uint64_t cube);
  void on_robot_returned(std::uint64_t);
  void on_chunk_done(std::uint64_t);
  void on_wake(std::uint64_t);

  const Scenario& scenario_;
  // The values the per-event code reads, copied so that each is one load.
  const int cycles_, cubes_per_cycle_;
  const double pick_fraction_, slowed_factor_, horizon_s_, chunk_s_;
  Engine sim_;
  PacingPolicy* policy_ = nullptr;
  TraceSink* trace_ = nullptr;
  std::span<const double> cube_times_;
  const double* cycle_cubes_ = nullptr; // the current cycle's B cube times

  Clock<human_states> human_;
  Clock<robot_states> robot_;
  double concurrent_ = 0;  ///< both agents active so far
  bool human_active_ = false, robot_active_ = false; ///< of the current states (for concurrent_)
  double joint_since_ = 0; ///< last state change of either agent
  int cycle_ = 0;
  int picks_ = 0;
  int placed_ = 0;
  int deliveries_ = 0;
  double cycle_start_ = 0;
  double ready_time_ = 0;
  double arrival_time_ = 0;
  double last_cube_s_ = 0;
  EventId wake_ = 0;
  double wake_at_ = 0;        // when wake_ fires
  bool shortcuts_ = true;
  std::vector<char> pick_events_; // per pick of a cycle: scheduled (a trace or the policy reads it)
  bool ask_at_placements_ = true; // the policy learns from placements (or no shortcuts)
  double chunks_until_ = 0;       // the last decision's Decision::chunks_until
  // The running chunk's end and the next B placement, held here rather than listed when the
  // engine allows (each keeps its place in the event order): they are most of a round's events.
  struct HeldEvent {
    double time = 0;
    EventId id = 0;
    bool pending = false;
  };
  HeldEvent chunk_end_, placement_;
  template <auto Method> void hold_or_schedule(HeldEvent& held, double time, std::uint64_t arg = 0);
  /// Whether `a` runs before `next` (a held event; null: the first listed event), in the
  /// engine's own order.
  bool precedes(const HeldEvent& a, const HeldEvent* next) const;
  void run_chunk_ends(const HeldEvent* next);
  RoundResult result_;
};

/// The work cell on the flat queue a round needs (sim/small_event_queue.hpp); the general engine
/// instantiation runs the same events in the same order (a test compares the two).
using WorkCell = BasicWorkCell<SmallEventQueue>;
extern template class BasicWorkCell<SmallEventQueue>;
extern template class BasicWorkCell<Simulation>;

} // namespace hrcsim::sim
