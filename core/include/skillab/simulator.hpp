// The simulator interface: the robot's world, stepped one action at a time.
#pragma once

#include <istream>
#include <ostream>
#include <stdexcept>

#include "skillab/export.hpp"
#include "skillab/plugin.hpp"
#include "skillab/roadmap.hpp"
#include "skillab/scene.hpp"
#include "skillab/types.hpp"

namespace skillab {

/// A world with a robot hand that moves over the roadmap's grid.
///
/// Lifecycle: construct (validates config) → kinematics() for the roadmap → set_roadmap() → reset()
/// → step()*. The same seed (PluginArgs::seed) and the same calls give bit-identical states on one
/// machine.
class SKILLAB_EXPORT Simulator {
 public:
  virtual ~Simulator() = default;

  /// The robot's forward kinematics, for growing the roadmap. Valid as long as the simulator lives.
  virtual const KinematicModel& kinematics() const = 0;

  /// Installs the roadmap the move actions travel on. Throws std::invalid_argument if it was grown
  /// for another chain (chain_id differs) or has no nodes.
  virtual void set_roadmap(const Roadmap& roadmap) = 0;

  /// Starts over: hand at `start`, open or (`hand_closed`) closed as if the robot had commanded
  /// Hand-close there before the episode, cup at its home pose, interactor idle. The hand is part
  /// of the robot's proprioceptive state (what it last told its hand), so the caller chooses it.
  /// Throws std::logic_error before set_roadmap(), std::out_of_range for a cell off the grid.
  virtual void reset(GridCell start, bool hand_closed) = 0;
  /// reset() with the hand open, as a robot starts.
  void reset(GridCell start) { reset(start, false); }

  /// One control step: North/East/South/West move the hand to the neighbouring roadmap node (a move
  /// off the grid leaves the pose unchanged); HandClose/HandOpen close or open the hand. The world
  /// (cup, interactor) advances by the same control period. Throws std::logic_error before reset().
  virtual void step(Action action) = 0;

  /// The hand's current roadmap cell: the agent's proprioceptive pose state (known to the agent).
  virtual GridCell hand_cell() const = 0;

  /// Fills `out` with the current scene (primitives and the eye cameras). `out` is cleared first.
  virtual void scene(SceneView& out) const = 0;

  /// Ground truth for evaluation only. The pipeline never feeds it to a learner.
  virtual GroundTruth ground_truth() const = 0;

  /// Writes everything that changes after reset() (poses, the world's random stream), so that a
  /// checkpointed run goes on exactly where it was (`skillab run --resume`). Returns false, writing
  /// nothing, when the simulator cannot: a resumed run then restarts it at the hand's cell.
  virtual bool save_state(std::ostream& out) const {
    (void)out;
    return false;
  }
  /// Reads what save_state() wrote, into a simulator made with the same config and roadmap. Throws
  /// std::runtime_error on input it did not write.
  virtual void load_state(std::istream& in) {
    (void)in;
    throw std::runtime_error("this simulator cannot restore a saved state");
  }
};

template <>
struct PluginKindOf<Simulator> {
  static constexpr PluginKind value = PluginKind::Simulator;
};

}  // namespace skillab
