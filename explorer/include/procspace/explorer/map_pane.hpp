// The design map mode (Talton et al. 2009, the KDE baseline): a map of the landmarks on the PCA plane with
// thumbnail icons (pan by drag, zoom by wheel or slider), the model under the cursor in the view beside it,
// click to select, an operator's layout mode (drag landmarks, undoable, stored), and a constraint list (fix
// parameters, the icons become conditional samples). All map logic is kde::MapSession's; this pane draws it
// and forwards input.
#pragma once
#include <QHash>
#include <QImage>
#include <QWidget>
#include <memory>
#include <optional>

#include "procspace/models/param_spec.hpp"
#include "procspace/sampling/kde/map_session.hpp"

class QComboBox;
class QPushButton;
class QUndoStack;
class QDoubleSpinBox;
class QLabel;
class QListWidget;
class QSlider;

namespace procspace::explorer {

class MeshView;

// The map itself: icons and landmark dots over the plane.
class MapCanvas : public QWidget {
  Q_OBJECT
 public:
  explicit MapCanvas(QWidget* parent = nullptr);
  void setModel(kde::MapSession* model);  // not owned; null shows `message`
  void setMessage(const QString& message);
  void setSelection(const Eigen::VectorXd& unit);  // marked on the map at its projection; empty: none
  // Recomputes the icons for the current view and repaints, only while shown; emits iconsChanged.
  void refresh();
  const std::vector<kde::MapIcon>& icons() const { return icons_; }
  void setIconImages(const QHash<QString, QImage>* images, const ParamSpec* spec);
  // Layout mode (2009 §4.1): a drag that starts on a stored landmark (its icon or dot) moves it, emitting
  // landmarkMoved on release; elsewhere a drag pans as usual.
  void setLayoutMode(bool on);
  bool layoutMode() const { return layoutMode_; }
  QSize sizeHint() const override { return {640, 560}; }
  QSize minimumSizeHint() const override { return {240, 200}; }

 signals:
  void iconsChanged();
  void viewChanged();  // pan or zoom
  void hovered(const Eigen::VectorXd& unit);
  void hoverEnded();
  void clicked(const Eigen::VectorXd& unit);
  void landmarkMoved(size_t landmark, const Eigen::Vector2d& from, const Eigen::Vector2d& to);

 protected:
  void paintEvent(QPaintEvent*) override;
  void resizeEvent(QResizeEvent*) override;
  void showEvent(QShowEvent*) override;
  void mousePressEvent(QMouseEvent*) override;
  void mouseMoveEvent(QMouseEvent*) override;
  void mouseReleaseEvent(QMouseEvent*) override;
  void wheelEvent(QWheelEvent*) override;
  void leaveEvent(QEvent*) override;

 private:
  const kde::MapIcon* iconAt(const QPointF& px) const;
  std::optional<size_t> landmarkAt(const QPointF& px) const;  // a stored landmark's icon or dot
  kde::MapSession* model_ = nullptr;
  QString message_;
  std::vector<kde::MapIcon> icons_;
  bool exhausted_ = false;
  Eigen::VectorXd selection_;
  const QHash<QString, QImage>* images_ = nullptr;
  const ParamSpec* spec_ = nullptr;
  QPointF press_;
  QPointF last_;
  bool dragged_ = false;
  bool layoutMode_ = false;
  std::optional<size_t> moving_;  // the landmark a layout drag moves
  Eigen::Vector2d movedTo_;       // where it is, on Pi
};

class MapPane : public QWidget {
  Q_OBJECT
 public:
  explicit MapPane(QWidget* parent = nullptr);
  ~MapPane() override;
  // Takes the model's map (null: none, `summary` says why) and the spec that names its parameters.
  void setModel(std::unique_ptr<kde::MapSession> model, const ParamSpec& spec, const QString& summary);
  kde::MapSession* model() const { return model_.get(); }
  MapCanvas* canvas() const { return canvas_; }
  MeshView* view() const { return view_; }
  void setSelection(const std::vector<double>& unit);
  // Raw params of the icons without a thumbnail yet.
  std::vector<Params> missingThumbnails() const;
  void setThumbnail(const Params& raw, const QImage& image);
  // Adds the model to the map at once (a session landmark); the caller stores it.
  void addLandmark(const std::vector<double>& unit);
  // Fixes parameter `index` at normalized `value` (the constraint list does this); throws ParamError.
  void addConstraint(size_t index, double value);
  void clearConstraints();
  static QString thumbnailKey(const Params& raw);
  // Where layout moves are kept (not owned; null: layout mode is off and disabled).
  void setLayoutStore(kde::LandmarkStore* store);
  QUndoStack* layoutUndo() const { return layoutUndo_; }
  // Layout mode: moves stored landmark i to `to` on the map and in the store, one undoable step.
  void moveLandmark(size_t landmark, const Eigen::Vector2d& to);

 signals:
  void iconsChanged();
  void hovered(const std::vector<double>& unit);
  void hoverEnded();
  void clicked(const std::vector<double>& unit);
  void constraintsChanged(const QString& description);  // e.g. "body.height = 0.8, ..." or "none"
  void saveRequested();
  void layoutChanged(const QString& description);  // e.g. "move landmark 12 to 0.31,-0.2"

 private:
  void applyConstraints();
  void placeLandmark(size_t landmark, const Eigen::Vector2d& to);  // store, session, repaint, log
  void syncZoomSlider();
  std::unique_ptr<kde::MapSession> model_;
  ParamSpec spec_;
  kde::Constraints constraints_;
  QHash<QString, QImage> thumbnails_;
  MapCanvas* canvas_;
  MeshView* view_;
  QSlider* zoom_;
  QComboBox* param_;
  QDoubleSpinBox* value_;
  QListWidget* constraintList_;
  QLabel* summary_;
  QPushButton* editLayout_;
  QUndoStack* layoutUndo_;
  kde::LandmarkStore* store_ = nullptr;
  friend class MoveLandmarkCommand;
};

}  // namespace procspace::explorer
