#include "procspace/explorer/explorer_controller.hpp"

#include <fmt/format.h>

#include <random>

#include "procspace/models/error.hpp"

namespace procspace::explorer {

Eigen::VectorXf steps_ahead(const train::LatentNavigator& navigator, train::Move move, int steps) {
  train::LatentNavigator ahead = navigator;
  for (int i = 0; i < steps; ++i) ahead.apply(move);
  return ahead.current();
}

StateCommand::StateCommand(ExplorerController* controller, const QString& text, ExplorerState before,
                           ExplorerState after, uint64_t merge_key)
    : QUndoCommand(text),
      controller_(controller),
      before_(std::move(before)),
      after_(std::move(after)),
      merge_key_(merge_key) {}

void StateCommand::undo() {
  controller_->applyState(before_);
}
void StateCommand::redo() {
  controller_->applyState(after_);
}

bool StateCommand::mergeWith(const QUndoCommand* other) {
  const auto* o = dynamic_cast<const StateCommand*>(other);
  if (o == nullptr || o->merge_key_ != merge_key_ || merge_key_ == 0) return false;
  after_ = o->after_;
  return true;
}

QString moveName(train::Move move) {
  return QString("%1%2").arg(move.direction > 0 ? '+' : '-').arg(QChar('X' + move.axis));
}

ExplorerController::ExplorerController(std::shared_ptr<const train::ModelSpace> space, InteractionLog* log,
                                       QObject* parent)
    : QObject(parent), space_(std::move(space)), log_(log), navigator_(space_->box()) {
  state_.current = navigator_.current();
  state_.step = navigator_.step();
}

void ExplorerController::applyState(const ExplorerState& state) {
  state_ = state;
  navigator_.set_current(state_.current);
  navigator_.set_step(state_.step);
  emit stateChanged();
}

void ExplorerController::resetState(const ExplorerState& state) {
  state.validate(space_->dimensions());
  undo_.clear();
  ExplorerState s = state;
  s.current = space_->box().clamp(s.current);
  applyState(s);
}

void ExplorerController::logAction(const QString& pane, const QString& action) {
  if (log_ == nullptr) return;
  try {
    const std::vector<float> z(state_.current.data(), state_.current.data() + state_.current.size());
    // The params of the model the pane shows: the map's selection, the sliders, or the latent point's.
    const std::vector<double> params = pane == "map" && !state_.map.empty() ? state_.map
                                       : pane == "sliders" && !state_.sliders.empty()
                                           ? state_.sliders
                                           : space_->decode_unit(state_.current);
    log_->record(pane.toStdString(), action.toStdString(), z, params);
  } catch (const Error& e) {
    emit failed(QString::fromStdString(e.what()));
  }
}

void ExplorerController::push(const QString& text, const QString& pane, ExplorerState after,
                              uint64_t merge_key) {
  if (after == state_) return;
  undo_.push(new StateCommand(this, text, state_, std::move(after), merge_key));
  logAction(pane, text);
}

void ExplorerController::move(train::Move move) {
  ExplorerState s = state_;
  s.current = navigator_.next(move);
  push(QString("Move %1").arg(moveName(move)), "navigation", std::move(s));
}

void ExplorerController::setCurrent(const Eigen::VectorXf& z, const QString& text, const QString& pane,
                                    uint64_t merge_key) {
  ExplorerState s = state_;
  s.current = space_->box().clamp(z);
  push(text, pane, std::move(s), merge_key);
}

void ExplorerController::setStep(double fraction) {
  train::LatentNavigator check = navigator_;
  check.set_step(fraction);  // throws for a bad step before anything changes
  ExplorerState s = state_;
  s.step = fraction;
  push(QString("Step %1").arg(fraction), "navigation", std::move(s));
}

void ExplorerController::saveCurrent(const QString& name) {
  if (name.trimmed().isEmpty()) throw Error("a saved model needs a name");
  ExplorerState s = state_;
  s.saved.push_back({name.trimmed().toStdString(), state_.current});
  push(QString("Save '%1'").arg(name.trimmed()), "gallery", std::move(s));
}

void ExplorerController::renameSaved(int index, const QString& name) {
  if (index < 0 || index >= int(state_.saved.size()))
    throw Error("rename: no saved model " + std::to_string(index));
  if (name.trimmed().isEmpty()) throw Error("a saved model needs a name");
  ExplorerState s = state_;
  s.saved[size_t(index)].name = name.trimmed().toStdString();
  push(QString("Rename to '%1'").arg(name.trimmed()), "gallery", std::move(s));
}

void ExplorerController::removeSaved(int index) {
  if (index < 0 || index >= int(state_.saved.size()))
    throw Error("remove: no saved model " + std::to_string(index));
  ExplorerState s = state_;
  const QString name = QString::fromStdString(s.saved[size_t(index)].name);
  s.saved.erase(s.saved.begin() + index);
  push(QString("Remove '%1'").arg(name), "gallery", std::move(s));
}

void ExplorerController::jumpToSaved(int index) {
  if (index < 0 || index >= int(state_.saved.size()))
    throw Error("jump: no saved model " + std::to_string(index));
  setCurrent(state_.saved[size_t(index)].latent,
             QString("Jump to '%1'").arg(QString::fromStdString(state_.saved[size_t(index)].name)),
             "gallery");
}

void ExplorerController::jumpToPreset(int index) {
  const ProceduralModel& m = space_->model();
  if (index < 0 || index >= int(m.presets().size()))
    throw Error(fmt::format("jump: the '{}' model has no preset {}", m.name(), index));
  const std::string& name = m.presets()[size_t(index)].name;
  setCurrent(space_->encode_shape(m.preset(name)), QString("Preset '%1'").arg(QString::fromStdString(name)),
             "gallery");
}

void ExplorerController::randomize(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const train::LatentBox& box = space_->box();
  Eigen::VectorXf z(box.dimensions());
  for (int i = 0; i < box.dimensions(); ++i) z[i] = box.min[i] + u(rng) * (box.max[i] - box.min[i]);
  setCurrent(z, "Randomize", "navigation");
}

void ExplorerController::blendSaved(const std::vector<double>& weights, uint64_t merge_key) {
  std::vector<Eigen::VectorXf> points;
  for (const SavedModel& m : state_.saved) points.push_back(m.latent);
  setCurrent(blend(weights, points), "Interpolate", "interpolation", merge_key);
}

void ExplorerController::setSliders(const std::vector<double>& unit, uint64_t merge_key) {
  if (unit.size() != space_->spec().size()) throw ParamError("sliders: wrong number of parameters");
  ExplorerState s = state_;
  s.sliders = unit;
  push("Edit sliders", "sliders", std::move(s), merge_key);
}

void ExplorerController::selectOnMap(const std::vector<double>& unit) {
  if (unit.size() != space_->spec().size())
    throw ParamError(
        fmt::format("map selection has {} parameters, the model has {}", unit.size(), space_->spec().size()));
  for (size_t i = 0; i < unit.size(); ++i)
    if (!(unit[i] >= 0.0 && unit[i] <= 1.0))
      throw ParamError(fmt::format("map selection: parameter {} is {}, outside [0, 1]", i, unit[i]));
  ExplorerState s = state_;
  s.map = unit;
  push("Select on map", "map", std::move(s));
}

train::Reconstruction ExplorerController::slidersToLatent() {
  const std::vector<double> unit =
      state_.sliders.empty() ? space_->decode_unit(state_.current) : state_.sliders;
  train::Reconstruction r = space_->reconstruct(unit);
  setCurrent(r.latent, "Sliders to latent", "sliders");
  return r;
}

}  // namespace procspace::explorer
