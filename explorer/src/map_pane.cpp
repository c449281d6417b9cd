#include "procspace/explorer/map_pane.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QMouseEvent>
#include <QPainter>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSlider>
#include <QSplitter>
#include <QUndoCommand>
#include <QUndoStack>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <cmath>

#include "procspace/explorer/mesh_view.hpp"
#include "procspace/explorer/widgets.hpp"

namespace procspace::explorer {
namespace {

constexpr int kZoomTicks = 1000;
constexpr double kDragThresholdPx = 4.0;

Eigen::Vector2d vec(const QPointF& p) {
  return {p.x(), p.y()};
}

std::vector<double> toStd(const Eigen::VectorXd& v) {
  return {v.data(), v.data() + v.size()};
}

}  // namespace

// One layout move (2009 §4.1): the landmark's map position in the session and in the store; undo puts it
// back where it was (stored explicitly, also when that was its projection).
class MoveLandmarkCommand : public QUndoCommand {
 public:
  MoveLandmarkCommand(MapPane* pane, size_t landmark, const Eigen::Vector2d& to)
      : pane_(pane), landmark_(landmark), from_(pane->model_->map().landmarks()[landmark].position), to_(to) {
    setText(QString("move landmark %1").arg(pane->model_->store_id(landmark)));
  }
  void redo() override { pane_->placeLandmark(landmark_, to_); }
  void undo() override { pane_->placeLandmark(landmark_, from_); }

 private:
  MapPane* pane_;
  size_t landmark_;
  Eigen::Vector2d from_, to_;
};

// ---- MapCanvas ----

MapCanvas::MapCanvas(QWidget* parent) : QWidget(parent) {
  setMouseTracking(true);
  setSizePolicy(QSizePolicy::Expanding, QSizePolicy::Expanding);
  setToolTip({});
}

void MapCanvas::setModel(kde::MapSession* model) {
  model_ = model;
  icons_.clear();
  if (model_) refresh();
  update();
}

void MapCanvas::setMessage(const QString& message) {
  message_ = message;
  update();
}

void MapCanvas::setSelection(const Eigen::VectorXd& unit) {
  selection_ = unit;
  update();
}

void MapCanvas::setLayoutMode(bool on) {
  layoutMode_ = on;
  moving_.reset();
  setCursor(on ? Qt::OpenHandCursor : Qt::ArrowCursor);
  update();
}

std::optional<size_t> MapCanvas::landmarkAt(const QPointF& px) const {
  const kde::MapIcon* icon = iconAt(px);
  if (icon && !icon->transient) return icon->landmark;
  for (size_t i = 0; i < model_->map().permanent_count(); ++i)
    if ((model_->to_screen(model_->map().landmarks()[i].position) - vec(px)).norm() <= 6.0) return i;
  return std::nullopt;
}

void MapCanvas::setIconImages(const QHash<QString, QImage>* images, const ParamSpec* spec) {
  images_ = images;
  spec_ = spec;
}

void MapCanvas::refresh() {
  // Only a shown canvas refreshes, at its final size: every refresh may add transient landmarks, so the
  // first view is the one `procspace map` renders for the same store, size, centre, zoom and seed.
  if (!model_ || !isVisible()) return;
  model_->set_viewport(std::max(1, width()), std::max(1, height()));
  const kde::MapRefresh r = model_->refresh();
  icons_ = r.icons;
  exhausted_ = r.exhausted();
  update();
  emit iconsChanged();
}

void MapCanvas::resizeEvent(QResizeEvent*) {
  refresh();
}

void MapCanvas::showEvent(QShowEvent*) {
  refresh();
}

void MapCanvas::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.fillRect(rect(), QColor(250, 250, 247));
  if (!model_) {
    p.setPen(QColor(70, 70, 70));
    p.drawText(rect().adjusted(16, 16, -16, -16), Qt::AlignCenter | Qt::TextWordWrap, message_);
    return;
  }
  p.setRenderHint(QPainter::Antialiasing);
  // Landmarks as dots: stored ones dark, the session's transient samples light (2008 §5.1).
  for (const kde::MapLandmark& l : model_->map().landmarks()) {
    const Eigen::Vector2d s = model_->to_screen(l.position);
    p.setPen(Qt::NoPen);
    p.setBrush(l.transient ? QColor(170, 180, 200) : QColor(70, 80, 100));
    p.drawEllipse(QPointF(s.x(), s.y()), 3.0, 3.0);
  }
  const double side = ArrowTile::kThumbSize;
  for (const kde::MapIcon& icon : icons_) {
    const QRectF r(icon.screen.x() - side / 2, icon.screen.y() - side / 2, side, side);
    p.setPen(QPen(icon.transient ? QColor(150, 160, 185) : QColor(60, 70, 95), 1.5));
    p.setBrush(QColor(240, 240, 240));
    p.drawRect(r);
    if (images_ && spec_) {
      const auto it = images_->constFind(MapPane::thumbnailKey(spec_->denormalize(toStd(icon.params))));
      if (it != images_->constEnd()) p.drawImage(r.adjusted(1, 1, -1, -1), *it);
    }
  }
  if (moving_ && dragged_) {  // layout mode: the landmark follows the cursor until released
    const Eigen::Vector2d s = model_->to_screen(movedTo_);
    p.setPen(QPen(QColor(200, 90, 20), 2.5, Qt::DashLine));
    p.setBrush(Qt::NoBrush);
    p.drawRect(QRectF(s.x() - side / 2, s.y() - side / 2, side, side));
  }
  if (selection_.size() == Eigen::Index(model_->dimensions())) {
    const Eigen::Vector2d s = model_->to_screen(model_->map().project(selection_));
    p.setPen(QPen(QColor(230, 120, 0), 2.5));
    p.setBrush(Qt::NoBrush);
    p.drawEllipse(QPointF(s.x(), s.y()), 9.0, 9.0);
  }
  p.setPen(QColor(90, 90, 90));
  p.drawText(rect().adjusted(8, 6, -8, -6), Qt::AlignLeft | Qt::AlignBottom,
             QString("zoom %1   centre %2,%3   %4 landmarks   %5 icons%6   %7")
                 .arg(model_->zoom(), 0, 'f', 2)
                 .arg(model_->centre().x(), 0, 'g', 4)
                 .arg(model_->centre().y(), 0, 'g', 4)
                 .arg(model_->map().landmarks().size())
                 .arg(icons_.size())
                 .arg(exhausted_ ? " (placement rounds ran out)" : "")
                 .arg(layoutMode_ ? "layout mode: drag a landmark to move it"
                                  : "drag to pan, wheel to zoom, click to select"));
}

const kde::MapIcon* MapCanvas::iconAt(const QPointF& px) const {
  const double half = ArrowTile::kThumbSize / 2.0;
  for (const kde::MapIcon& icon : icons_)
    if (std::abs(px.x() - icon.screen.x()) <= half && std::abs(px.y() - icon.screen.y()) <= half)
      return &icon;
  return nullptr;
}

void MapCanvas::mousePressEvent(QMouseEvent* e) {
  press_ = last_ = e->position();
  dragged_ = false;
  moving_.reset();
  if (model_ && layoutMode_ && e->button() == Qt::LeftButton) moving_ = landmarkAt(press_);
  if (moving_) movedTo_ = model_->map().landmarks()[*moving_].position;
}

void MapCanvas::mouseMoveEvent(QMouseEvent* e) {
  if (!model_) return;
  const QPointF pos = e->position();
  if (e->buttons() & Qt::LeftButton) {
    dragged_ = dragged_ || QLineF(press_, pos).length() > kDragThresholdPx;
    if (dragged_ && moving_) {
      movedTo_ = model_->to_map(vec(pos));
      update();
    } else if (dragged_) {
      model_->pan(vec(pos - last_));
      last_ = pos;
      refresh();
      emit viewChanged();
    }
    return;
  }
  // Hovering an icon shows its model; elsewhere M(cursor), the model between the icons (2008 §5).
  const kde::MapIcon* icon = iconAt(pos);
  emit hovered(icon ? icon->params : model_->params_at(vec(pos)));
}

void MapCanvas::mouseReleaseEvent(QMouseEvent* e) {
  if (model_ && moving_ && dragged_) {
    const size_t landmark = *moving_;
    moving_.reset();
    emit landmarkMoved(landmark, model_->map().landmarks()[landmark].position,
                       model_->to_map(vec(e->position())));
    return;
  }
  moving_.reset();
  if (!model_ || e->button() != Qt::LeftButton || dragged_) return;
  const kde::MapIcon* icon = iconAt(e->position());
  emit clicked(icon ? icon->params : model_->params_at(vec(e->position())));
}

void MapCanvas::wheelEvent(QWheelEvent* e) {
  if (!model_) return;
  model_->zoom_at(std::pow(1.0015, e->angleDelta().y()), vec(e->position()));
  refresh();
  emit viewChanged();
}

void MapCanvas::leaveEvent(QEvent*) {
  emit hoverEnded();
}

// ---- MapPane ----

MapPane::MapPane(QWidget* parent) : QWidget(parent) {
  canvas_ = new MapCanvas;
  canvas_->setMessage("Open a bundle to see its design map");
  canvas_->setIconImages(&thumbnails_, &spec_);
  view_ = new MeshView;
  view_->setMessage("Hover the map to see its models");

  zoom_ = new QSlider(Qt::Horizontal);
  zoom_->setRange(0, kZoomTicks);
  zoom_->setToolTip("Zoom (also the mouse wheel over the map)");
  connect(zoom_, &QSlider::valueChanged, this, [this](int tick) {
    if (!model_) return;
    const double t = double(tick) / kZoomTicks;
    model_->set_zoom(kde::MapSession::kMinZoom *
                     std::pow(kde::MapSession::kMaxZoom / kde::MapSession::kMinZoom, t));
    canvas_->refresh();
  });
  connect(canvas_, &MapCanvas::viewChanged, this, &MapPane::syncZoomSlider);
  connect(canvas_, &MapCanvas::iconsChanged, this, &MapPane::iconsChanged);
  connect(canvas_, &MapCanvas::hovered, this, [this](const Eigen::VectorXd& u) { emit hovered(toStd(u)); });
  connect(canvas_, &MapCanvas::hoverEnded, this, &MapPane::hoverEnded);
  connect(canvas_, &MapCanvas::clicked, this, [this](const Eigen::VectorXd& u) { emit clicked(toStd(u)); });

  // Layout mode (2009 §4.1): an operator drags landmarks to a semantic layout, kept in the landmark store.
  layoutUndo_ = new QUndoStack(this);
  editLayout_ = new QPushButton("Edit layout");
  editLayout_->setCheckable(true);
  editLayout_->setEnabled(false);
  editLayout_->setToolTip("Operators: drag landmarks to new map positions (stored, undoable)");
  connect(editLayout_, &QPushButton::toggled, canvas_, &MapCanvas::setLayoutMode);
  auto* undoLayout = new QPushButton("Undo move");
  auto* redoLayout = new QPushButton("Redo move");
  undoLayout->setEnabled(false);
  redoLayout->setEnabled(false);
  connect(undoLayout, &QPushButton::clicked, layoutUndo_, &QUndoStack::undo);
  connect(redoLayout, &QPushButton::clicked, layoutUndo_, &QUndoStack::redo);
  connect(layoutUndo_, &QUndoStack::canUndoChanged, undoLayout, &QPushButton::setEnabled);
  connect(layoutUndo_, &QUndoStack::canRedoChanged, redoLayout, &QPushButton::setEnabled);
  connect(canvas_, &MapCanvas::landmarkMoved, this,
          [this](size_t landmark, const Eigen::Vector2d&, const Eigen::Vector2d& to) {
            moveLandmark(landmark, to);
          });

  // Constraints (2009 §4.3): pick a parameter, set its value, the map samples the conditional density.
  param_ = new QComboBox;
  param_->setToolTip("Parameter to hold fixed");
  value_ = new QDoubleSpinBox;
  value_->setDecimals(3);
  connect(param_, &QComboBox::currentIndexChanged, this, [this](int i) {
    if (i < 0 || size_t(i) >= spec_.size()) return;
    const Param& p = spec_[size_t(i)];
    value_->setRange(p.min, p.max);
    value_->setSingleStep((p.max - p.min) / 100.0);
    value_->setValue(p.default_value);
  });
  auto* fix = new QPushButton("Fix");
  connect(fix, &QPushButton::clicked, this, [this] {
    const int i = param_->currentIndex();
    if (i < 0 || size_t(i) >= spec_.size()) return;
    const Param& p = spec_[size_t(i)];
    addConstraint(size_t(i), p.max > p.min ? (value_->value() - p.min) / (p.max - p.min) : 0.0);
  });
  constraintList_ = new QListWidget;
  constraintList_->setMaximumHeight(110);
  auto* remove = new QPushButton("Remove");
  connect(remove, &QPushButton::clicked, this, [this] {
    const int row = constraintList_->currentRow();
    if (row < 0 || size_t(row) >= constraints_.size()) return;
    constraints_.erase(constraints_.begin() + row);
    applyConstraints();
  });
  auto* clear = new QPushButton("Clear");
  connect(clear, &QPushButton::clicked, this, &MapPane::clearConstraints);
  auto* save = new QPushButton("Save to map");
  save->setToolTip("Add the selected model to the landmark store: the map grows as people use it");
  connect(save, &QPushButton::clicked, this, &MapPane::saveRequested);
  summary_ = new QLabel;
  summary_->setWordWrap(true);

  auto* constraintsBox = new QGroupBox("Constraints");
  auto* cl = new QVBoxLayout(constraintsBox);
  auto* pick = new QHBoxLayout;
  pick->addWidget(param_, 1);
  pick->addWidget(value_);
  pick->addWidget(fix);
  cl->addLayout(pick);
  cl->addWidget(constraintList_);
  auto* buttons = new QHBoxLayout;
  buttons->addWidget(remove);
  buttons->addWidget(clear);
  buttons->addStretch();
  cl->addLayout(buttons);

  auto* left = new QWidget;
  auto* ll = new QVBoxLayout(left);
  ll->setContentsMargins(0, 0, 0, 0);
  ll->addWidget(canvas_, 1);
  auto* zoomRow = new QHBoxLayout;
  zoomRow->addWidget(new QLabel("Zoom"));
  zoomRow->addWidget(zoom_, 1);
  zoomRow->addWidget(editLayout_);
  zoomRow->addWidget(undoLayout);
  zoomRow->addWidget(redoLayout);
  ll->addLayout(zoomRow);
  auto* right = new QWidget;
  auto* rl = new QVBoxLayout(right);
  rl->setContentsMargins(0, 0, 0, 0);
  rl->addWidget(view_, 1);
  rl->addWidget(constraintsBox);
  rl->addWidget(save);
  rl->addWidget(summary_);
  auto* split = new QSplitter(Qt::Horizontal);
  split->addWidget(left);
  split->addWidget(right);
  split->setStretchFactor(0, 3);
  split->setStretchFactor(1, 2);
  (new QHBoxLayout(this))->addWidget(split);
}

MapPane::~MapPane() = default;

QString MapPane::thumbnailKey(const Params& raw) {
  QString key = "raw";
  for (double v : raw) key += ":" + QString::number(v, 'g', 7);
  return key;
}

void MapPane::setModel(std::unique_ptr<kde::MapSession> model, const ParamSpec& spec,
                       const QString& summary) {
  canvas_->setModel(nullptr);
  model_ = std::move(model);
  spec_ = spec;
  constraints_.clear();
  constraintList_->clear();
  thumbnails_.clear();
  {
    const QSignalBlocker block(param_);
    param_->clear();
    for (size_t i = 0; i < spec_.size(); ++i)
      param_->addItem(QString("%1 [%2, %3]")
                          .arg(QString::fromStdString(spec_[i].name))
                          .arg(spec_[i].min, 0, 'g', 4)
                          .arg(spec_[i].max, 0, 'g', 4));
  }
  param_->setCurrentIndex(-1);
  if (spec_.size() > 0) param_->setCurrentIndex(0);
  summary_->setText(summary);
  canvas_->setMessage(model_ ? QString() : summary);
  canvas_->setModel(model_.get());
  syncZoomSlider();
}

void MapPane::setLayoutStore(kde::LandmarkStore* store) {
  store_ = store;
  layoutUndo_->clear();
  editLayout_->setChecked(false);
  editLayout_->setEnabled(store_ != nullptr);
}

void MapPane::moveLandmark(size_t landmark, const Eigen::Vector2d& to) {
  if (!model_ || !store_ || landmark >= model_->map().permanent_count() || !to.allFinite()) return;
  layoutUndo_->push(new MoveLandmarkCommand(this, landmark, to));
}

void MapPane::placeLandmark(size_t landmark, const Eigen::Vector2d& to) {
  try {
    store_->set_layout(model_->store_id(landmark), to);  // first: a failed write changes nothing
    model_->move_landmark(landmark, to);
  } catch (const std::exception& e) {
    QMessageBox::warning(this, "Layout", QString("The move was not stored: %1").arg(e.what()));
    return;
  }
  canvas_->refresh();
  emit layoutChanged(QString("move landmark %1 to %2,%3")
                         .arg(model_->store_id(landmark))
                         .arg(to.x(), 0, 'g', 5)
                         .arg(to.y(), 0, 'g', 5));
}

void MapPane::setSelection(const std::vector<double>& unit) {
  canvas_->setSelection(Eigen::Map<const Eigen::VectorXd>(unit.data(), Eigen::Index(unit.size())));
}

std::vector<Params> MapPane::missingThumbnails() const {
  std::vector<Params> out;
  for (const kde::MapIcon& icon : canvas_->icons()) {
    Params raw = spec_.denormalize(toStd(icon.params));
    if (!thumbnails_.contains(thumbnailKey(raw))) out.push_back(std::move(raw));
  }
  return out;
}

void MapPane::setThumbnail(const Params& raw, const QImage& image) {
  thumbnails_.insert(thumbnailKey(raw), image);
  if (thumbnails_.size() > 600) thumbnails_.clear();  // a long session's pans; re-rendered on demand
  canvas_->update();
}

void MapPane::addLandmark(const std::vector<double>& unit) {
  if (!model_) return;
  model_->add_landmark(Eigen::Map<const Eigen::VectorXd>(unit.data(), Eigen::Index(unit.size())));
  canvas_->refresh();
}

void MapPane::addConstraint(size_t index, double value) {
  kde::Constraints next = constraints_;
  std::erase_if(next, [&](const kde::Constraint& c) { return c.index == index; });
  next.push_back({index, value});
  if (model_) model_->set_constraints(next);  // throws before anything changes
  constraints_ = std::move(next);
  applyConstraints();
}

void MapPane::clearConstraints() {
  constraints_.clear();
  applyConstraints();
}

void MapPane::applyConstraints() {
  if (model_) model_->set_constraints(constraints_);
  constraintList_->clear();
  QStringList parts;
  for (const kde::Constraint& c : constraints_) {
    const Param& p = spec_[c.index];
    const QString text = QString("%1 = %2")
                             .arg(QString::fromStdString(p.name))
                             .arg(p.min + c.value * (p.max - p.min), 0, 'g', 4);
    constraintList_->addItem(text);
    parts << text;
  }
  canvas_->refresh();
  emit constraintsChanged(parts.isEmpty() ? QString("none") : parts.join(", "));
}

void MapPane::syncZoomSlider() {
  if (!model_) return;
  const QSignalBlocker block(zoom_);
  const double t = std::log(model_->zoom() / kde::MapSession::kMinZoom) /
                   std::log(kde::MapSession::kMaxZoom / kde::MapSession::kMinZoom);
  zoom_->setValue(int(std::lround(t * kZoomTicks)));
}

}  // namespace procspace::explorer
