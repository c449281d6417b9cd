#include "procspace/explorer/widgets.hpp"

#include "procspace/explorer/explorer_controller.hpp"

#include <QHBoxLayout>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <cmath>
#include <numbers>

namespace procspace::explorer {

QColor axisColor(int axis) {
  static const QColor colors[] = {QColor(215, 40, 40), QColor(30, 160, 60), QColor(40, 80, 220)};
  return axis >= 0 && axis < 3 ? colors[axis] : QColor(90, 90, 90);
}

// ---- ArrowTile ----

namespace {

QLabel* thumbLabel(const QString& tip) {
  auto* l = new QLabel;
  l->setFixedSize(ArrowTile::kThumbSize, ArrowTile::kThumbSize);
  l->setAlignment(Qt::AlignCenter);
  l->setFrameShape(QFrame::StyledPanel);
  l->setToolTip(tip);
  l->setText("...");
  return l;
}

QIcon arrowIcon(train::Move move) {
  QPixmap pm(40, 40);
  pm.fill(Qt::transparent);
  QPainter p(&pm);
  p.setRenderHint(QPainter::Antialiasing);
  p.setBrush(axisColor(move.axis));
  p.setPen(Qt::NoPen);
  QPolygonF arrow;
  if (move.direction > 0)
    arrow << QPointF(6, 14) << QPointF(22, 14) << QPointF(22, 5) << QPointF(36, 20) << QPointF(22, 35)
          << QPointF(22, 26) << QPointF(6, 26);
  else
    arrow << QPointF(34, 14) << QPointF(18, 14) << QPointF(18, 5) << QPointF(4, 20) << QPointF(18, 35)
          << QPointF(18, 26) << QPointF(34, 26);
  p.drawPolygon(arrow);
  return QIcon(pm);
}

}  // namespace

ArrowTile::ArrowTile(train::Move move, const QString& shortcutText, QWidget* parent)
    : QWidget(parent), move_(move) {
  button_ = new QToolButton;
  button_->setIcon(arrowIcon(move));
  button_->setIconSize(QSize(40, 40));
  button_->setText(moveName(move));
  button_->setToolButtonStyle(Qt::ToolButtonTextUnderIcon);
  button_->setToolTip(QString("Move %1 by one step (%2)").arg(moveName(move), shortcutText));
  button_->setStyleSheet(
      QString("QToolButton { color: %1; font-weight: bold; }").arg(axisColor(move.axis).name()));
  next_ = thumbLabel("The next model: one step along this arrow");
  last_ = thumbLabel("The last model: the edge of the latent box along this arrow");
  auto* layout = new QHBoxLayout(this);
  layout->setContentsMargins(2, 2, 2, 2);
  // The arrow sits on the side facing the central view: thumbnails outside, arrow inside.
  if (move.direction > 0) {
    layout->addWidget(button_);
    layout->addWidget(next_);
    layout->addWidget(last_);
  } else {
    layout->addWidget(last_);
    layout->addWidget(next_);
    layout->addWidget(button_);
  }
  connect(button_, &QToolButton::clicked, this, [this] { emit pressed(move_); });
}

static QPixmap thumbPixmap(const QImage& image) {
  if (image.isNull()) return {};
  return QPixmap::fromImage(image.scaled(ArrowTile::kThumbSize - 4, ArrowTile::kThumbSize - 4,
                                         Qt::KeepAspectRatio, Qt::SmoothTransformation));
}

void ArrowTile::setNext(const QImage& image) {
  next_->setPixmap(thumbPixmap(image));
}
void ArrowTile::setLast(const QImage& image) {
  last_->setPixmap(thumbPixmap(image));
}
void ArrowTile::setAtEdge(bool atEdge) {
  button_->setEnabled(!atEdge);
}

// ---- InterpolationPane ----

InterpolationPane::InterpolationPane(QWidget* parent) : QWidget(parent) {
  setMinimumSize(220, 200);
  setToolTip("Drag inside the polygon to blend the saved models at its corners");
}

void InterpolationPane::setModels(const QStringList& names, const QList<QImage>& thumbnails) {
  const bool countChanged = names.size() != names_.size();
  names_ = names;
  thumbnails_ = thumbnails;
  polygon_ = names.isEmpty() ? Polygon{} : regular_polygon(int(names.size()));
  if (countChanged) handle_ = Eigen::Vector2d::Zero();
  update();
}

QPointF InterpolationPane::toWidget(const Eigen::Vector2d& p) const {
  const double r = std::min(width(), height()) / 2.0 - 40.0;
  return {width() / 2.0 + p.x() * r, height() / 2.0 - p.y() * r};
}

Eigen::Vector2d InterpolationPane::fromWidget(const QPointF& q) const {
  const double r = std::max(1.0, std::min(width(), height()) / 2.0 - 40.0);
  return {(q.x() - width() / 2.0) / r, (height() / 2.0 - q.y()) / r};
}

void InterpolationPane::dragTo(const Eigen::Vector2d& position) {
  if (polygon_.empty()) return;
  handle_ = clamp_to_polygon(polygon_, position);
  update();
  emit weightsChanged(barycentric_coordinates(kind_, polygon_, handle_));
}

void InterpolationPane::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), palette().base());
  if (names_.size() < 2) {
    p.setPen(palette().color(QPalette::Text));
    p.drawText(rect().adjusted(10, 10, -10, -10), Qt::AlignCenter | Qt::TextWordWrap,
               "Save two or more models to interpolate between them");
    if (names_.isEmpty()) return;
  }
  QPolygonF poly;
  for (const auto& v : polygon_) poly << toWidget(v);
  p.setPen(QPen(QColor(120, 120, 120), 1.5));
  p.setBrush(QColor(225, 232, 245));
  if (poly.size() >= 2) p.drawPolygon(poly);
  const std::vector<double> w =
      polygon_.empty() ? std::vector<double>{} : barycentric_coordinates(kind_, polygon_, handle_);
  for (int i = 0; i < names_.size(); ++i) {
    const QPointF c = toWidget(polygon_[size_t(i)]);
    const QRectF box(c.x() - 28, c.y() - 28, 56, 56);
    p.setPen(QPen(QColor(80, 80, 80), 1));
    p.setBrush(Qt::white);
    p.drawRect(box);
    if (i < thumbnails_.size() && !thumbnails_[i].isNull())
      p.drawImage(box.adjusted(1, 1, -1, -1), thumbnails_[i]);
    p.setPen(palette().color(QPalette::Text));
    const QString label = QString("%1 (%2)").arg(names_[i]).arg(w.empty() ? 0.0 : w[size_t(i)], 0, 'f', 2);
    p.drawText(QRectF(c.x() - 60, c.y() + 28, 120, 16), Qt::AlignCenter, label);
  }
  if (names_.size() >= 2) {
    const QPointF h = toWidget(handle_);
    p.setPen(QPen(Qt::black, 2));
    p.setBrush(QColor(255, 200, 0));
    p.drawEllipse(h, 8, 8);
  }
}

void InterpolationPane::mousePressEvent(QMouseEvent* e) {
  if (names_.size() < 2) return;
  emit dragStarted();
  dragTo(fromWidget(e->position()));
}

void InterpolationPane::mouseMoveEvent(QMouseEvent* e) {
  if (names_.size() < 2 || !(e->buttons() & Qt::LeftButton)) return;
  dragTo(fromWidget(e->position()));
}

// ---- PositioningPane ----

PositioningPane::PositioningPane(QWidget* parent) : QWidget(parent) {
  setMinimumSize(200, 180);
  setToolTip("The current point in the latent box; drag to rotate the frame");
}

void PositioningPane::setBox(const train::LatentBox& box) {
  box_ = box;
  update();
}

void PositioningPane::setPoint(const Eigen::VectorXf& z) {
  point_ = z;
  update();
}

QPointF PositioningPane::project(const Eigen::Vector3d& c) const {
  const double yaw = yaw_ * std::numbers::pi / 180.0;
  const double pitch = pitch_ * std::numbers::pi / 180.0;
  // Latent axes x, y, z drawn as screen x, depth, up: rotate about the vertical, then tilt.
  const double x1 = std::cos(yaw) * c.x() - std::sin(yaw) * c.y();
  const double d1 = std::sin(yaw) * c.x() + std::cos(yaw) * c.y();
  const double up = std::cos(pitch) * c.z() - std::sin(pitch) * d1;
  const double s = std::min(width(), height()) / 3.6;
  return {width() / 2.0 + s * x1, height() / 2.0 - s * up};
}

void PositioningPane::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), palette().base());
  const int dims = box_.dimensions();
  if (dims == 0) return;
  auto corner = [](int bits) {
    return Eigen::Vector3d(bits & 1 ? 1 : -1, bits & 2 ? 1 : -1, bits & 4 ? 1 : -1);
  };
  p.setPen(QPen(QColor(150, 150, 150), 1, Qt::DashLine));
  for (int a = 0; a < 8; ++a)
    for (int bit : {1, 2, 4})
      if (!(a & bit)) p.drawLine(project(corner(a)), project(corner(a | bit)));
  const Eigen::Vector3d origin = corner(0);
  for (int axis = 0; axis < std::min(dims, 3); ++axis) {
    Eigen::Vector3d end = origin;
    end[axis] = 1.0;
    p.setPen(QPen(axisColor(axis), 3));
    p.drawLine(project(origin), project(end));
    p.drawText(project(end) + QPointF(4, -4), QString(QChar('X' + axis)));
  }
  if (point_.size() != dims) return;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (int i = 0; i < std::min(dims, 3); ++i) {
    const double extent = box_.max[i] - box_.min[i];
    c[i] = extent > 0 ? 2.0 * (point_[i] - box_.min[i]) / extent - 1.0 : 0.0;
  }
  // Guides from the point to the three back planes, coloured by the axis they measure.
  for (int axis = 0; axis < std::min(dims, 3); ++axis) {
    Eigen::Vector3d foot = c;
    foot[axis] = -1.0;
    p.setPen(QPen(axisColor(axis), 1, Qt::DotLine));
    p.drawLine(project(c), project(foot));
  }
  p.setPen(QPen(Qt::black, 1.5));
  p.setBrush(QColor(255, 200, 0));
  p.drawEllipse(project(c), 6, 6);
}

void PositioningPane::mousePressEvent(QMouseEvent* e) {
  last_ = e->position().toPoint();
}

void PositioningPane::mouseMoveEvent(QMouseEvent* e) {
  if (!(e->buttons() & Qt::LeftButton)) return;
  const QPoint d = e->position().toPoint() - last_;
  last_ = e->position().toPoint();
  yaw_ += d.x() * 0.6;
  pitch_ = std::clamp(pitch_ + d.y() * 0.6, -89.0, 89.0);
  update();
}

}  // namespace procspace::explorer
