// The explorer's view model: the undoable ExplorerState, the latent navigator and the interaction log.
// Every change goes through the QUndoStack as a StateCommand (before/after states), so undo restores the
// exact state; widgets only call these slots and repaint on stateChanged(). No widget code here.
#pragma once
#include <QObject>
#include <QString>
#include <QUndoCommand>
#include <QUndoStack>
#include <memory>

#include "procspace/explorer/interaction_log.hpp"
#include "procspace/explorer/session.hpp"
#include "procspace/models/barycentric.hpp"
#include "procspace/train/latent_navigator.hpp"
#include "procspace/train/model_space.hpp"

namespace procspace::explorer {

// The point `steps` steps along the arrow from the navigator's current point (clamped to the box).
Eigen::VectorXf steps_ahead(const train::LatentNavigator& navigator, train::Move move, int steps);

class ExplorerController;

// Sets the controller to `after` on redo and to `before` on undo. Commands with the same merge key (one
// drag, one slider gesture) merge into a single undo step.
class StateCommand : public QUndoCommand {
 public:
  StateCommand(ExplorerController* controller, const QString& text, ExplorerState before, ExplorerState after,
               uint64_t merge_key = 0);
  void undo() override;
  void redo() override;
  int id() const override { return merge_key_ == 0 ? -1 : 1; }
  bool mergeWith(const QUndoCommand* other) override;

 private:
  ExplorerController* controller_;
  ExplorerState before_;
  ExplorerState after_;
  uint64_t merge_key_;
};

class ExplorerController : public QObject {
  Q_OBJECT
 public:
  // `log` may be null (no logging); it must outlive the controller.
  ExplorerController(std::shared_ptr<const train::ModelSpace> space, InteractionLog* log,
                     QObject* parent = nullptr);

  const train::ModelSpace& space() const { return *space_; }
  const ExplorerState& state() const { return state_; }
  const train::LatentNavigator& navigator() const { return navigator_; }
  QUndoStack* undoStack() { return &undo_; }
  InteractionLog* log() const { return log_; }

  // A key for mergeable commands: call once at the start of a drag or slider gesture.
  uint64_t beginGesture() { return ++gesture_; }

  void move(train::Move move);  // one arrow press
  void setCurrent(const Eigen::VectorXf& z, const QString& text, const QString& pane, uint64_t merge_key = 0);
  void setStep(double fraction);
  void saveCurrent(const QString& name);
  void renameSaved(int index, const QString& name);
  void removeSaved(int index);
  void jumpToSaved(int index);
  void randomize(uint64_t seed);  // uniform in the latent box
  // Moves to the encoded latent point of the model's preset `index` (ProceduralModel::presets() order),
  // clamped to the box; undoable, logged in the gallery pane. Throws Error for an index out of range.
  void jumpToPreset(int index);
  // The interpolation pane: sum_i w_i z_i over the saved models.
  void blendSaved(const std::vector<double>& weights, uint64_t merge_key);
  void setSliders(const std::vector<double>& unit, uint64_t merge_key);
  // The design map: selects the model at normalized params `unit` (an icon or M(cursor)), undoable.
  void selectOnMap(const std::vector<double>& unit);
  // Sliders -> latent navigation: encodes the slider params to the nearest latent point (undoable).
  train::Reconstruction slidersToLatent();

  // Replaces the whole state without an undo entry (opening a session) and clears the undo stack.
  void resetState(const ExplorerState& state);
  // Used by StateCommand: sets the state, emits stateChanged().
  void applyState(const ExplorerState& state);
  void logAction(const QString& pane, const QString& action);

 signals:
  void stateChanged();
  // An error the UI should show (e.g. the log could not be written); the state is unchanged.
  void failed(const QString& message);

 private:
  void push(const QString& text, const QString& pane, ExplorerState after, uint64_t merge_key = 0);
  std::shared_ptr<const train::ModelSpace> space_;
  InteractionLog* log_;
  train::LatentNavigator navigator_;
  ExplorerState state_;
  QUndoStack undo_;
  uint64_t gesture_ = 0;
};

QString moveName(train::Move move);  // "+X", "-Z", ...

}  // namespace procspace::explorer
